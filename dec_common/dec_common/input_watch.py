"""SilenceWatch (core/silent_inputs) on a node: a 1 s timer, the graph from rclpy, the console.

`arrived(topic)` may be called from any callback thread."""

import threading
import time
from typing import Sequence, Type

from rclpy.node import Node

from dec_common.core.silent_inputs import SilenceWatch, WatchedInput

CHECK_PERIOD_S = 1.0


def type_name(message_type: Type) -> str:
    """'naoqi_bridge_msgs/msg/AudioBuffer', as the graph names it."""
    return f'{message_type.__module__.split(".")[0]}/msg/{message_type.__name__}'


class InputWatch:

    def __init__(self, node: Node, inputs: Sequence[WatchedInput], timeout_s: float,
                 callback_group=None):
        self._node = node
        self._lock = threading.Lock()
        self._watch = SilenceWatch(inputs, time.monotonic(), timeout_s)
        self._timer = node.create_timer(CHECK_PERIOD_S, self._check,
                                        callback_group=callback_group)

    def arrived(self, topic: str) -> None:
        with self._lock:
            line = self._watch.arrived(topic, time.monotonic())
        if line:
            self._node.get_logger().info(line)

    def heard(self, topic: str, callback):
        """`callback` for a subscription to `topic` (as remapped), telling the watch first."""
        def heard(message):
            self.arrived(topic)
            callback(message)
        return heard

    def _check(self) -> None:
        with self._lock:
            warnings = self._watch.due(time.monotonic(), self._published_elsewhere)
        for warning in warnings:
            self._node.get_logger().warning(warning)

    def _published_elsewhere(self):
        """The graph's topics that some other node publishes (not those only subscribed to,
        nor this node's own outputs)."""
        node = self._node
        own = (node.get_name(), node.get_namespace())
        return [(topic, types) for topic, types in node.get_topic_names_and_types()
                if any((info.node_name, info.node_namespace) != own
                       for info in node.get_publishers_info_by_topic(topic))]

    def close(self) -> None:
        self._node.destroy_timer(self._timer)
