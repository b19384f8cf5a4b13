# One final transcript tied to the person track who said it, published by speaker_matching
# on /speech_event/speaker for every /speech_event/utterance.

# stamp: the utterance's start; frame_id: the head frame the azimuths are in (Head).
std_msgs/Header header

# the transcript and its time span, as in dec_interfaces/Utterance.
string text
builtin_interfaces/Time start
builtin_interfaces/Time end

# direction of the sound over the span in degrees, (-180, 180], head frame (0 ahead, 90 to
# the robot's left): the confidence-weighted circular mean of the localization estimates in
# the span; NaN when there were none.
float32 azimuth
# number of localization estimates in the span.
uint32 localization_estimates
# person_label_id of /personDetection/data whose direction is nearest the sound's within the
# node's tolerance; "" when nobody matches (no estimate, no person, or all too far off).
string person_label_id
# that person's azimuth in the head frame and its absolute difference from `azimuth`, in
# degrees; NaN when no person was chosen.
float32 person_azimuth
float32 angular_difference
# number of person tracks compared (with a position or an image bearing).
uint32 candidates
