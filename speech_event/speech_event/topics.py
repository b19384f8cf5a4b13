"""The topics, service and action of the speech_event nodes (spec Tables 8-10), named once
for the nodes, the bag tools and the tests. The microphone topic is a parameter
(`microphone_topic`); this is its default, naoqi_driver's."""

MICROPHONE = '/naoqi_driver/audio'
TEXT = '/speech_event/text'
# beyond the spec: each transcript with its time span (dec_interfaces/Utterance)
UTTERANCE = '/speech_event/utterance'
# beyond the spec: each transcript tied to a person track (speaker_matching)
SPEAKER = '/speech_event/speaker'
VAD_PROBABILITY = '/speech_event/vad_speech_prob'
SET_ENABLED = '/speech_event/set_enabled'
RECOGNITION_ACTION = '/speech_recognition_action'
AZIMUTH = '/speech_localization/azimuth'
DIRECTION = '/speech_localization/direction'
CONFIDENCE = '/speech_localization/confidence'
SOURCE_POSE = '/speech_localization/source_pose'
VISUALIZATION = '/speech_localization/visualization'
# beyond the spec: each estimate stamped with its confidence (dec_interfaces/SoundDirection)
ESTIMATE = '/speech_localization/estimate'
