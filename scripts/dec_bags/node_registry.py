"""What replay needs to know of each node: how to start it, what it reads and writes.

`inputs` are the topics a node subscribes once it is ready (nodes create their
subscriptions last, after their models are loaded); `echoes` maps an input topic to the
outputs that carry its header stamp, for lock-step playback. The module issues fill these
in as the nodes gain their subscriptions.
"""

from dataclasses import dataclass, field
from typing import Dict, Tuple

DIAGNOSTICS = {'/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray'}
# what the vision nodes read with their packaged configuration (camera: realsense, raw)
REALSENSE_COLOR = '/camera/color/image_raw'
REALSENSE_DEPTH = '/camera/aligned_depth_to_color/image_raw'


@dataclass(frozen=True)
class NodeSpec:
    name: str
    package: str
    executable: str
    config_file: str
    outputs: Dict[str, str]
    inputs: Tuple[str, ...] = ()
    echoes: Dict[str, Tuple[str, ...]] = field(default_factory=dict)


NODES = {spec.name: spec for spec in (
    NodeSpec('person_detection', 'person_detection', 'person_detection',
             'person_detection_configuration.yaml',
             outputs={'/personDetection/data': 'dec_interfaces/msg/PersonDetection',
                      '/personDetection/debug': 'sensor_msgs/msg/Image',
                      '/personDetection/depth_debug': 'sensor_msgs/msg/Image',
                      **DIAGNOSTICS},
             inputs=(REALSENSE_COLOR, REALSENSE_DEPTH),
             echoes={REALSENSE_COLOR: ('/personDetection/data',)}),
    NodeSpec('face_detection', 'face_detection', 'face_detection',
             'face_detection_configuration.yaml',
             outputs={'/faceDetection/data': 'dec_interfaces/msg/FaceDetection',
                      '/faceDetection/debug': 'sensor_msgs/msg/Image',
                      **DIAGNOSTICS}),
    NodeSpec('speech_recognition', 'speech_event', 'speech_recognition',
             'speech_event_configuration.yaml',
             outputs={'/speech_event/text': 'std_msgs/msg/String',
                      '/speech_event/vad_speech_prob': 'std_msgs/msg/Float32',
                      **DIAGNOSTICS}),
    NodeSpec('speech_localization', 'speech_event', 'speech_localization',
             'speech_event_configuration.yaml',
             outputs={'/speech_localization/azimuth': 'std_msgs/msg/Float32',
                      '/speech_localization/direction': 'geometry_msgs/msg/Vector3Stamped',
                      '/speech_localization/confidence': 'std_msgs/msg/Float32',
                      '/speech_localization/source_pose': 'geometry_msgs/msg/PoseStamped',
                      '/speech_localization/visualization': 'visualization_msgs/msg/Marker',
                      **DIAGNOSTICS},
             inputs=('/naoqi_driver/audio',)),
    NodeSpec('audio_recorder', 'speech_event', 'audio_recorder',
             'speech_event_configuration.yaml', outputs={}, inputs=('/naoqi_driver/audio',)),
)}

DEFAULT_NODES = ('person_detection', 'face_detection', 'speech_recognition',
                 'speech_localization')
