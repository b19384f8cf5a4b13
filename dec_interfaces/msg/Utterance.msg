# One final transcript of speech_recognition with when it was said, published on
# /speech_event/utterance beside /speech_event/text (which carries the text alone). Times are
# in the clock of the audio messages' stamps (naoqi_driver's arrival stamps turned into
# sample times), the clock of /speech_localization/estimate and of the camera images.

# stamp: the utterance's start (= start); frame_id: the audio messages' frame (Head).
std_msgs/Header header

# the verbatim transcript (never empty).
string text
# time of the first sample of the transcribed audio (the pre-speech buffer included).
builtin_interfaces/Time start
# time at which the silence after the utterance's last speech began (or the cut).
builtin_interfaces/Time end
