"""Record topics into a rosbag2 MCAP bag (rosbags writer, rclpy raw subscriptions)."""

import threading
import time
from collections import Counter
from pathlib import Path
from typing import Callable, Dict, Optional

from rclpy.node import Node
from rosbags.rosbag2 import StoragePlugin, Writer

from dec_bags.ros_io import RECORDER_QOS, message_class
from dec_bags.typestore import typestore


class BagRecorder:
    """Writes every message received on `topics` ({topic: msgtype}) to the bag at `path`.

    Messages are stored as received (serialised CDR) with the receive time as log time.
    `on_message(topic, cdr)` is called after each write (replay's lock-step uses it).
    """

    def __init__(self, node: Node, path: Path, topics: Dict[str, str],
                 on_message: Optional[Callable[[str, bytes], None]] = None):
        self.path = Path(path)
        self.counts: Counter = Counter({topic: 0 for topic in topics})
        self._on_message = on_message
        self._lock = threading.Lock()
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections = {}
        self._subscriptions = []
        for topic, msgtype in sorted(topics.items()):
            self._connections[topic] = self._writer.add_connection(
                topic, msgtype, typestore=typestore())
            self._subscriptions.append(node.create_subscription(
                message_class(msgtype), topic,
                lambda cdr, topic=topic: self._write(topic, cdr), RECORDER_QOS, raw=True))
        self._node = node
        self._closed = False

    def _write(self, topic: str, cdr: bytes) -> None:
        with self._lock:
            if self._closed:
                return
            self._writer.write(self._connections[topic], time.time_ns(), cdr)
            self.counts[topic] += 1
        if self._on_message is not None:
            self._on_message(topic, cdr)

    def close(self) -> None:
        """Stop recording and finalise the bag (idempotent)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        for subscription in self._subscriptions:
            self._node.destroy_subscription(subscription)
        self._writer.close()
