"""The message types the bags hold: ROS 2 Humble's, plus naoqi_bridge_msgs, dec_interfaces
and the hri_msgs subset.

The custom types are registered from the workspace's own .msg files, so bags and nodes can
never disagree about a definition.
"""

import functools

from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from dec_bags.workspace import WORKSPACE

_MSG_FILES = {
    'naoqi_bridge_msgs/msg/AudioBuffer':
        WORKSPACE / 'scripts/underlay/naoqi_bridge_msgs/msg/AudioBuffer.msg',
    'dec_interfaces/msg/PersonDetection': WORKSPACE / 'dec_interfaces/msg/PersonDetection.msg',
    'dec_interfaces/msg/FaceDetection': WORKSPACE / 'dec_interfaces/msg/FaceDetection.msg',
    'dec_interfaces/msg/Utterance': WORKSPACE / 'dec_interfaces/msg/Utterance.msg',
    'dec_interfaces/msg/SoundDirection': WORKSPACE / 'dec_interfaces/msg/SoundDirection.msg',
    'dec_interfaces/msg/SpeakerUtterance':
        WORKSPACE / 'dec_interfaces/msg/SpeakerUtterance.msg',
    'hri_msgs/msg/IdsList': WORKSPACE / 'hri_msgs/msg/IdsList.msg',
    'hri_msgs/msg/NormalizedRegionOfInterest2D':
        WORKSPACE / 'hri_msgs/msg/NormalizedRegionOfInterest2D.msg',
    'hri_msgs/msg/LiveSpeech': WORKSPACE / 'hri_msgs/msg/LiveSpeech.msg',
}


@functools.lru_cache(maxsize=1)
def typestore():
    """Humble's typestore with the workspace's custom messages registered."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    types = {}
    for name, path in _MSG_FILES.items():
        types.update(get_types_from_msg(path.read_text(), name))
    store.register(types)
    return store

