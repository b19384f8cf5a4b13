"""Small rclpy glue shared by the player, the recorder and replay."""

import importlib
import struct
from typing import Optional, Tuple

from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy


def message_class(msgtype: str):
    """The rclpy class of a type named like 'sensor_msgs/msg/Image'."""
    package, kind, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def header_stamp_ns(cdr: bytes) -> Optional[int]:
    """The header stamp of a serialised message whose first field is a std_msgs/Header.

    Read straight from the CDR bytes (4-byte encapsulation, then int32 sec, uint32 nanosec),
    so lock-step replay needs no deserialisation. None when the bytes are too short.
    """
    if len(cdr) < 12:
        return None
    little_endian = cdr[1] == 0x01
    sec, nanosec = struct.unpack_from('<iI' if little_endian else '>iI', cdr, 4)
    return sec * 1_000_000_000 + nanosec


def stamp_text(stamp_ns: int) -> str:
    return f'{stamp_ns // 1_000_000_000}.{stamp_ns % 1_000_000_000:09d}'


# Publishers of replayed data: reliable, so a reliable subscriber (the recorder) gets every
# message, and still matched by the nodes' best-effort sensor-data subscriptions.
PLAYER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                        reliability=ReliabilityPolicy.RELIABLE)
# Recorder subscriptions: reliable with a deep queue, matching the nodes' reliable outputs.
RECORDER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                          reliability=ReliabilityPolicy.RELIABLE)


def split_topic_type(text: str) -> Tuple[str, str]:
    """'/topic:pkg/msg/Type' -> ('/topic', 'pkg/msg/Type')."""
    topic, sep, msgtype = text.rpartition(':')
    if not sep or not topic.startswith('/') or msgtype.count('/') != 2:
        raise ValueError(f"expected TOPIC:pkg/msg/Type, got '{text}'")
    return topic, msgtype
