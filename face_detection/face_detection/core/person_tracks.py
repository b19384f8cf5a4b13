"""The person tracks from /personDetection/data that a face frame is matched against.

person_detection works on the same camera frames and stamps its answer with the frame's
stamp, so a face frame is best matched with the person answer of the same stamp. When that
answer has not come yet and person detection is alive (it answered within the timeout), the
face frame waits for it, up to objectDetectionTimeout; it stops waiting as soon as person
detection answers that frame or a later one (it skipped this one). Before the first answer,
person detection counts as alive while its publisher exists, or during a start-up grace
(discovery may not have found it yet), and a frame then waits at least until the grace ends,
so the first frames of a replay get their answers too. Then the answer nearest in stamp is
used, if it is within objectDetectionTimeout of the frame; otherwise none is.
"""

import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Callable, Deque, Optional, Tuple

import numpy as np

# answers kept: a couple of seconds at 15 fps
_HISTORY = 30


@dataclass(frozen=True)
class PersonBoxes:
    stamp_ns: int
    track_ids: Tuple[str, ...]
    xyxy: np.ndarray    # [N, 4] colour-image pixels


class PersonTracks:
    """Filled from the subscription callback, read from the frame worker thread."""

    def __init__(self, timeout_s: float, source_present: Callable[[], bool] = lambda: False,
                 startup_grace_s: float = 0.0):
        self.timeout_s = timeout_s
        self._source_present = source_present
        self._grace_end = time.monotonic() + startup_grace_s
        self._condition = threading.Condition()
        self._answers: Deque[PersonBoxes] = deque(maxlen=_HISTORY)
        self._last_arrival = -float('inf')

    def add(self, persons: PersonBoxes) -> None:
        with self._condition:
            self._answers.append(persons)
            self._last_arrival = time.monotonic()
            self._condition.notify_all()

    def for_frame(self, stamp_ns: int) -> Optional[PersonBoxes]:
        """The person answer for the frame stamped `stamp_ns`, waiting for it if it is due;
        None when there is none within objectDetectionTimeout of the frame."""
        deadline = time.monotonic() + self.timeout_s
        with self._condition:
            if not self._answers:
                deadline = max(deadline, self._grace_end)
            while self._is_due(stamp_ns):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    break
                self._condition.wait(remaining)
            return self._nearest(stamp_ns)

    def _is_due(self, stamp_ns: int) -> bool:
        if any(answer.stamp_ns >= stamp_ns for answer in self._answers):
            return False
        if not self._answers:
            return self._source_present() or time.monotonic() < self._grace_end
        return time.monotonic() - self._last_arrival <= self.timeout_s

    def _nearest(self, stamp_ns: int) -> Optional[PersonBoxes]:
        timeout_ns = self.timeout_s * 1e9
        candidates = [answer for answer in self._answers
                      if abs(answer.stamp_ns - stamp_ns) <= timeout_ns]
        return min(candidates, key=lambda answer: abs(answer.stamp_ns - stamp_ns),
                   default=None)
