"""Small rclpy glue shared by the player, the recorder and replay."""

import importlib
import struct
import threading
from contextlib import contextmanager
from typing import Iterator, Optional, Tuple

import rclpy
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from dec_common.executors import SingleThreadedSpinner

# Destroying a node under a spin that is still running crashes in rcl: the spin thread is
# always joined first, for as long as a loaded machine may need.
SPIN_JOIN_TIMEOUT_S = 60.0


@contextmanager
def spun_node(name: str) -> Iterator[Node]:
    """rclpy initialised and a node spun on a background thread, for the tools and the
    benchmarks; on exit the spin stops, then the node is destroyed and rclpy shut down."""
    rclpy.init()
    node = rclpy.create_node(name)
    executor = SingleThreadedSpinner()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, name=f'{name}-spin', daemon=True)
    spinner.start()
    try:
        yield node
    finally:
        executor.shutdown()
        spinner.join(timeout=SPIN_JOIN_TIMEOUT_S)
        if spinner.is_alive():
            raise RuntimeError(f'{name}: the spin thread did not stop within '
                               f'{SPIN_JOIN_TIMEOUT_S:.0f} s')
        node.destroy_node()
        rclpy.shutdown()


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
