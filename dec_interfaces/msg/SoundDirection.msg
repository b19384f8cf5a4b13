# One accepted estimate of speech_localization, published on /speech_localization/estimate
# together with its unstamped /speech_localization/azimuth and /speech_localization/confidence.

# stamp: the centre of the analysed audio window; frame_id: the microphones' frame (Head).
std_msgs/Header header

# azimuth of the source in degrees, (-180, 180], counter-clockwise from the head's x axis
# (0 ahead, 90 to the robot's left).
float32 azimuth
# (peak - mean) / mean of the SRP-PHAT map; at least the node's confidence_threshold.
float32 confidence
