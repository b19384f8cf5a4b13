"""Every node of the workspace, described once: how to start it (package, executable, its
parameters file and the launch argument that names one, its class for the in-one-process
stack) and what it reads and writes. The launch files, launch_all's in-one-process stack,
the bag tools (replay, soak), the benchmarks and the tests all read it from here.

`inputs` are the topics a node subscribes once it is ready (nodes create their
subscriptions last, after their models are loaded); an entry that is a tuple is satisfied by
any one of its topics (raw or compressed images, as the node's parameters choose).
`echoes` maps an input topic to the outputs that carry its header stamp, for lock-step
playback.
"""

from dataclasses import dataclass, field
from typing import Dict, Tuple, Union

from face_detection import topics as face_topics
from hri_bridge import topics as hri_topics
from person_detection import topics as person_topics
from speech_event import topics as speech_topics

DIAGNOSTICS = {'/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray'}
# what the vision nodes read with their packaged configuration (camera: realsense, raw)
REALSENSE_COLOR = '/camera/color/image_raw'
REALSENSE_DEPTH = '/camera/aligned_depth_to_color/image_raw'
REALSENSE_COLOR_JPEG = REALSENSE_COLOR + '/compressed'
REALSENSE_DEPTH_PNG = REALSENSE_DEPTH + '/compressedDepth'
# raw or compressed, as useCompressed selects
RGBD_INPUTS = ((REALSENSE_COLOR, REALSENSE_COLOR_JPEG), (REALSENSE_DEPTH, REALSENSE_DEPTH_PNG))


@dataclass(frozen=True)
class NodeSpec:
    name: str
    package: str
    executable: str
    config_file: str
    outputs: Dict[str, str]
    inputs: Tuple[Union[str, Tuple[str, ...]], ...] = ()
    echoes: Dict[str, Tuple[str, ...]] = field(default_factory=dict)
    # in the whole stack: the launch argument naming its parameters file, and 'module:Class'
    params_argument: str = ''
    node_class: str = ''


NODES = {spec.name: spec for spec in (
    NodeSpec('person_detection', 'person_detection', 'person_detection',
             'person_detection_configuration.yaml',
             outputs={person_topics.DATA: 'dec_interfaces/msg/PersonDetection',
                      person_topics.DEBUG: 'sensor_msgs/msg/Image',
                      person_topics.DEPTH_DEBUG: 'sensor_msgs/msg/Image',
                      **DIAGNOSTICS},
             inputs=RGBD_INPUTS,
             echoes={REALSENSE_COLOR: (person_topics.DATA,),
                     REALSENSE_COLOR_JPEG: (person_topics.DATA,)},
             params_argument='person_params',
             node_class='person_detection.person_detection_implementation:PersonDetectionNode'),
    NodeSpec('face_detection', 'face_detection', 'face_detection',
             'face_detection_configuration.yaml',
             outputs={face_topics.DATA: 'dec_interfaces/msg/FaceDetection',
                      face_topics.DEBUG: 'sensor_msgs/msg/Image',
                      **DIAGNOSTICS},
             inputs=RGBD_INPUTS,
             echoes={REALSENSE_COLOR: (face_topics.DATA,),
                     REALSENSE_COLOR_JPEG: (face_topics.DATA,)},
             params_argument='face_params',
             node_class='face_detection.face_detection_implementation:FaceDetectionNode'),
    NodeSpec('speech_recognition', 'speech_event', 'speech_recognition',
             'speech_event_configuration.yaml',
             outputs={speech_topics.TEXT: 'std_msgs/msg/String',
                      speech_topics.UTTERANCE: 'dec_interfaces/msg/Utterance',
                      speech_topics.VAD_PROBABILITY: 'std_msgs/msg/Float32',
                      **DIAGNOSTICS},
             inputs=(speech_topics.MICROPHONE,), params_argument='speech_params',
             node_class='speech_event.speech_event_implementation:SpeechRecognitionNode'),
    NodeSpec('speech_localization', 'speech_event', 'speech_localization',
             'speech_event_configuration.yaml',
             outputs={speech_topics.AZIMUTH: 'std_msgs/msg/Float32',
                      speech_topics.DIRECTION: 'geometry_msgs/msg/Vector3Stamped',
                      speech_topics.CONFIDENCE: 'std_msgs/msg/Float32',
                      speech_topics.SOURCE_POSE: 'geometry_msgs/msg/PoseStamped',
                      speech_topics.VISUALIZATION: 'visualization_msgs/msg/Marker',
                      speech_topics.ESTIMATE: 'dec_interfaces/msg/SoundDirection',
                      **DIAGNOSTICS},
             inputs=(speech_topics.MICROPHONE,), params_argument='speech_params',
             node_class='speech_event.speech_event_localization:SpeechLocalizationNode'),
    # beyond the spec, off by default: transcripts tied to person tracks
    NodeSpec('speaker_matching', 'speech_event', 'speaker_matching',
             'speech_event_configuration.yaml',
             outputs={speech_topics.SPEAKER: 'dec_interfaces/msg/SpeakerUtterance',
                      **DIAGNOSTICS},
             inputs=(speech_topics.UTTERANCE, speech_topics.ESTIMATE, person_topics.DATA),
             params_argument='speech_params',
             node_class='speech_event.speech_event_speaker_matching:SpeakerMatchingNode'),
    NodeSpec('audio_recorder', 'speech_event', 'audio_recorder',
             'speech_event_configuration.yaml', outputs=dict(DIAGNOSTICS),
             inputs=(speech_topics.MICROPHONE,)),
    # optional ROS4HRI (REP-155) output, off by default; its per-id topics come and go
    NodeSpec('ros4hri_bridge', 'hri_bridge', 'ros4hri_bridge',
             'hri_bridge_configuration.yaml',
             outputs={hri_topics.FACES_TRACKED: 'hri_msgs/msg/IdsList',
                      hri_topics.BODIES_TRACKED: 'hri_msgs/msg/IdsList',
                      hri_topics.PERSONS_TRACKED: 'hri_msgs/msg/IdsList',
                      hri_topics.VOICES_TRACKED: 'hri_msgs/msg/IdsList', **DIAGNOSTICS},
             inputs=(person_topics.DATA, face_topics.DATA, speech_topics.SPEAKER),
             params_argument='hri_params',
             node_class='hri_bridge.hri_bridge_implementation:HriBridgeNode'),
)}

DEFAULT_NODES = ('person_detection', 'face_detection', 'speech_recognition',
                 'speech_localization')

# the in-one-process stack: runs any of the nodes above but audio_recorder (processes.start_stack)
LAUNCH_ALL = NodeSpec('launch_all', 'launch_all', 'launch_all', config_file='', outputs={})
