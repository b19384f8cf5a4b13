"""A recorder for topics that appear and go while a test runs (REP-155's per-id topics)."""

import threading
from typing import Callable, Dict

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

# transient local: a latched message published before the subscription matched still comes
_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                  durability=DurabilityPolicy.TRANSIENT_LOCAL)


class AppearingTopicsRecorder:
    """Subscribes to every topic for which `wanted(topic)` holds as it appears in `node`'s
    graph, if its type is one of `classes` ('pkg/msg/Name' -> class), and keeps what comes."""

    def __init__(self, node, wanted: Callable[[str], bool], classes: Dict[str, type]):
        self._node = node
        self._wanted = wanted
        self._classes = classes
        self._subscriptions = {}
        self._messages = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()

    def _watch(self):
        while not self._stop.wait(0.02):
            for topic, types in self._node.get_topic_names_and_types():
                if (topic not in self._subscriptions and self._wanted(topic)
                        and types[0] in self._classes):
                    self._subscriptions[topic] = self._node.create_subscription(
                        self._classes[types[0]], topic,
                        lambda msg, topic=topic: self._keep(topic, msg), _QOS)

    def _keep(self, topic, msg):
        with self._lock:
            self._messages.setdefault(topic, []).append(msg)

    def received(self, topic):
        with self._lock:
            return list(self._messages.get(topic, []))

    def topics(self):
        """The topics that something came on."""
        with self._lock:
            return list(self._messages)

    def published(self, topic):
        """Whether a publisher of `topic` is in the graph."""
        return bool(self._node.get_publishers_info_by_topic(topic))

    def close(self):
        """Stop watching; what came, per topic."""
        self._stop.set()
        self._thread.join(timeout=10)
        with self._lock:
            return dict(self._messages)
