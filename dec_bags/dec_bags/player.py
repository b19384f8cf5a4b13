"""Play a rosbag2 bag (MCAP or sqlite3) into ROS 2 with its recorded timing.

Messages are published as the serialised bytes stored in the bag. With lock-step, each
message on a trigger topic is answered by the nodes before the next one on that topic goes
out, so every frame is processed whatever the machine's speed and a regression run is
deterministic; the recorded timing of the other topics is kept, shifted by the waits.

A subscriber only takes data from a publisher once its own side of discovery has seen it,
which is not observable from here; so in lock-step the first message of each trigger topic
is sent again (same bytes, same stamp) until the nodes answer it.
"""

import threading
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Set, Tuple

from rclpy.node import Node
from rosbags.highlevel import AnyReader

from dec_bags.ros_io import PLAYER_QOS, header_stamp_ns, message_class, stamp_text
from dec_bags.typestore import typestore
from dec_common.detections_qos import DETECTIONS_QOS
from person_detection import topics as person_topics

# played as person_detection publishes it, so that face_detection gets the first answers
PERSON_TOPIC = person_topics.DATA

# lock-step: how long to wait for the answer to a trigger topic's first message before
# sending it again, and how often
_FIRST_ANSWER_WAIT_S = 1.0
_FIRST_ANSWER_TRIES = 10


class EchoTracker:
    """Remembers which header stamps have come back on which output topics."""

    def __init__(self):
        self._seen: Dict[str, Set[int]] = defaultdict(set)
        self._changed = threading.Condition()

    def notify(self, topic: str, cdr: bytes) -> None:
        stamp = header_stamp_ns(cdr)
        if stamp is None:
            return
        with self._changed:
            self._seen[topic].add(stamp)
            self._changed.notify_all()

    def wait(self, stamp: int, topics: Iterable[str], timeout: float) -> List[str]:
        """Block until `stamp` has come back on every topic; return the topics it did not."""
        topics = list(topics)
        deadline = time.monotonic() + timeout
        with self._changed:
            while True:
                missing = [t for t in topics if stamp not in self._seen[t]]
                remaining = deadline - time.monotonic()
                if not missing or remaining <= 0:
                    return missing
                self._changed.wait(remaining)


@dataclass
class PlayStats:
    published: Counter = field(default_factory=Counter)
    # (trigger topic, stamp, output topics that never answered)
    lockstep_misses: List[Tuple[str, str, List[str]]] = field(default_factory=list)
    lockstep_wait_s: float = 0.0
    duration_s: float = 0.0


class BagPlayer:
    """Publishes the messages of `bag` on `node`.

    topics: only these topics (default: all). rate: playback speed factor (0 = as fast as
    possible). lockstep: {trigger topic: output topics that echo its header stamp}, answered
    through `tracker`.
    """

    def __init__(self, node: Node, bag: Path, topics: Optional[Iterable[str]] = None,
                 rate: float = 1.0, lockstep: Optional[Dict[str, Iterable[str]]] = None,
                 tracker: Optional[EchoTracker] = None, lockstep_timeout: float = 10.0):
        if lockstep and tracker is None:
            raise ValueError('lock-step playback needs an EchoTracker fed by the outputs')
        self.bag = Path(bag)
        self._rate = rate
        self._lockstep = {topic: list(outputs) for topic, outputs in (lockstep or {}).items()}
        self._tracker = tracker
        self._lockstep_timeout = lockstep_timeout
        self._reader = AnyReader([self.bag], default_typestore=typestore())
        self._reader.open()
        wanted = set(topics) if topics is not None else None
        self._connections = [c for c in self._reader.connections
                             if wanted is None or c.topic in wanted]
        if wanted is not None and not self._connections:
            # (rosbags would read every connection when given none)
            raise ValueError(f'{self.bag}: none of the topics {sorted(wanted)} is in it')
        self.topics = {c.topic: c.msgtype for c in self._connections}
        self._publishers = {
            topic: node.create_publisher(message_class(msgtype), topic,
                                         DETECTIONS_QOS if topic == PERSON_TOPIC else PLAYER_QOS)
            for topic, msgtype in self.topics.items()}

    def wait_for_subscribers(self, timeout: float,
                             topics: Optional[Iterable[str]] = None) -> List[str]:
        """Wait until the publishers of `topics` (default: all) have matched a subscriber;
        return the topics that did not within `timeout`."""
        topics = [t for t in (self.topics if topics is None else topics) if t in self.topics]
        deadline = time.monotonic() + timeout
        while True:
            unmatched = [t for t in topics if self._publishers[t].get_subscription_count() == 0]
            if not unmatched or time.monotonic() > deadline:
                return unmatched
            time.sleep(0.02)

    def play(self, stop: Optional[threading.Event] = None, lockstep: bool = True) -> PlayStats:
        """Play the bag once (again, if called again); lockstep=False ignores the lock-step
        topics given at construction for this run."""
        stats = PlayStats()
        waits_for = self._lockstep if lockstep else {}
        pending: Dict[str, Tuple[int, bytes]] = {}   # trigger topic -> (stamp, message) unanswered
        answered_once: Set[str] = set()
        wall_start = time.monotonic()
        paused = 0.0
        bag_start = None
        for connection, log_time, cdr in self._reader.messages(connections=self._connections):
            if stop is not None and stop.is_set():
                break
            bag_start = log_time if bag_start is None else bag_start
            topic = connection.topic
            if topic in pending:
                paused += self._await_echo(topic, *pending.pop(topic), stats, answered_once)
            if self._rate > 0:
                delay = wall_start + paused + (log_time - bag_start) / 1e9 / self._rate \
                    - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            data = bytes(cdr)
            self._publishers[topic].publish(data)
            stats.published[topic] += 1
            if topic in waits_for:
                stamp = header_stamp_ns(data)
                if stamp is not None:
                    pending[topic] = (stamp, data)
        for topic, (stamp, cdr) in pending.items():
            self._await_echo(topic, stamp, cdr, stats, answered_once)
        stats.lockstep_wait_s = paused
        stats.duration_s = time.monotonic() - wall_start
        return stats

    def _await_echo(self, topic: str, stamp: int, cdr: bytes, stats: PlayStats,
                    answered_once: Set[str]) -> float:
        started = time.monotonic()
        outputs = self._lockstep[topic]
        if topic not in answered_once:
            for _ in range(_FIRST_ANSWER_TRIES):
                if not self._tracker.wait(stamp, outputs, _FIRST_ANSWER_WAIT_S):
                    break
                self._publishers[topic].publish(cdr)
            answered_once.add(topic)
        missing = self._tracker.wait(stamp, outputs, self._lockstep_timeout)
        if missing:
            stats.lockstep_misses.append((topic, stamp_text(stamp), missing))
        return time.monotonic() - started

    def close(self) -> None:
        self._reader.close()
