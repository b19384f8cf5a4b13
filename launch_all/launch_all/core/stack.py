"""What the whole stack is, decided without launch imports, for launch_all.launch.py (ROS 2
installs) and the in-one-process launch_all executable (anywhere); tested.

In start order: the drivers (dec_common.core.drivers: the camera's when `launch_camera`,
naoqi_driver for the microphones when the robot's address is given), then person_detection,
then face_detection (which associates faces with person tracks), then speech_recognition and
speech_localization on one audio stream. The camera is the `camera` launch argument, else the
person_detection configuration's; both vision nodes are given it, so they read the same
topics. Every node is remapped to the drivers the stack does not start (`driver_layout`).
"""

from typing import Dict, List, Mapping, Sequence

from dec_common.core.drivers import RobotConnection, driver_plan
from dec_common.core.launch_support import NodeLaunch, configured, parse_flag
from launch_all.core.nodes import DEFAULT_NODES, NODES, NodeSpec
from speech_event import topics as speech_topics


STACK_NODES = tuple(NODES[name] for name in DEFAULT_NODES)
NODES_BY_NAME = {node.name: node for node in STACK_NODES}
VISION_NODES = ('person_detection', 'face_detection')
SPEECH_NODES = ('speech_recognition', 'speech_localization')
DEFAULT_CAMERA = 'realsense'
DEFAULT_AUDIO_TOPIC = speech_topics.MICROPHONE
CONFIG_FILES = {'person_params': ('person_detection', 'person_detection_configuration.yaml'),
                'face_params': ('face_detection', 'face_detection_configuration.yaml'),
                'speech_params': ('speech_event', 'speech_event_configuration.yaml')}


def chosen_nodes(names: str) -> List[NodeSpec]:
    """The stack's nodes named in a comma-separated list, in start order; 'all' for all."""
    wanted = [name.strip() for name in names.split(',') if name.strip()]
    if wanted == ['all']:
        return list(STACK_NODES)
    unknown = sorted(set(wanted) - set(NODES_BY_NAME))
    if unknown or not wanted:
        raise ValueError(f"unknown node(s) {', '.join(unknown) or '(none given)'}; "
                         f"choose from {', '.join(NODES_BY_NAME)} or all")
    return [node for node in STACK_NODES if node.name in wanted]


def microphone_topic(speech_params: Sequence[str]) -> str:
    """The one audio topic both speech nodes read; ValueError when their groups disagree."""
    topics = {configured(speech_params, name, 'microphone_topic') or DEFAULT_AUDIO_TOPIC
              for name in SPEECH_NODES}
    if len(topics) > 1:
        raise ValueError(f'{", ".join(speech_params)}: speech_recognition and '
                         f'speech_localization read different audio topics '
                         f'({", ".join(sorted(topics))}); give one with audio_topic')
    return topics.pop()


def stack_plan(params_files: Mapping[str, Sequence[str]], nodes: Sequence[NodeSpec] = STACK_NODES,
               camera: str = '', launch_camera: str = 'true', audio_topic: str = '',
               robot: RobotConnection = RobotConnection(),
               driver_layout: str = 'stack') -> List[NodeLaunch]:
    """The nodes to start, in order, each with its parameters (files, then overrides).

    `params_files` maps each params argument (person_params, ...) to its files, later ones
    overriding earlier ones. ValueError names a bad launch argument.
    """
    names = {node.name for node in nodes}
    if names & set(VISION_NODES):
        camera = camera or configured(params_files['person_params'], 'person_detection',
                                      'camera') or DEFAULT_CAMERA
    if names & set(SPEECH_NODES):
        audio_topic = audio_topic or microphone_topic(params_files['speech_params'])
    drivers = driver_plan(camera if names & set(VISION_NODES) else None,
                          parse_flag('launch_camera', launch_camera),
                          bool(names & set(SPEECH_NODES)), robot, driver_layout)
    plan = list(drivers.drivers)
    for node in nodes:
        overrides: Dict[str, object] = (
            {'camera': camera} if node.name in VISION_NODES else {'microphone_topic': audio_topic})
        files = tuple(str(path) for path in params_files[node.params_argument])
        plan.append(NodeLaunch(node.package, node.name, node.name,
                               parameters=files + (overrides,),
                               remappings=drivers.remappings))
    return plan
