"""Pair colour and depth frames by stamp, like message_filters' ApproximateTimeSynchronizer
for two topics (message_filters does not exist where ROS comes from pip).

A colour frame is paired with the depth frame nearest in time within `slop`; a colour frame
for which a nearer depth may still come waits in a short queue. Frames that can no longer be
paired are dropped and counted. When depth stops (or never comes), `DepthWatch` says so and
colour frames go on alone.
"""

from collections import deque
from typing import Any, Callable, Deque, Optional, Tuple

Pair = Tuple[Any, Any]


class RgbdPairer:

    def __init__(self, slop_s: float, queue_size: int = 10):
        self._slop_ns = int(slop_s * 1e9)
        self._colors: Deque[Tuple[int, Any]] = deque(maxlen=queue_size)
        self._depths: Deque[Tuple[int, Any]] = deque(maxlen=queue_size)
        self.unpaired_colors = 0

    def add_color(self, stamp_ns: int, frame: Any) -> Optional[Pair]:
        if len(self._colors) == self._colors.maxlen:
            self.unpaired_colors += 1   # the oldest falls out of the queue
        self._colors.append((stamp_ns, frame))
        return self._pair()

    def add_depth(self, stamp_ns: int, frame: Any) -> Optional[Pair]:
        self._depths.append((stamp_ns, frame))
        return self._pair()

    def _pair(self) -> Optional[Pair]:
        """The newest colour frame with a depth partner; older colour frames are dropped."""
        for index in range(len(self._colors) - 1, -1, -1):
            stamp, color = self._colors[index]
            depth_index = self._nearest_depth(stamp)
            if depth_index is None:
                continue
            depth_stamp, depth = self._depths[depth_index]
            if not self._is_final(stamp, depth_stamp):
                continue
            self.unpaired_colors += index
            for _ in range(index + 1):
                self._colors.popleft()
            for _ in range(depth_index + 1):
                self._depths.popleft()
            return color, depth
        return None

    def _nearest_depth(self, stamp: int) -> Optional[int]:
        best = None
        for index, (depth_stamp, _depth) in enumerate(self._depths):
            gap = abs(depth_stamp - stamp)
            if gap <= self._slop_ns and (best is None or gap < best[0]):
                best = (gap, index)
        return None if best is None else best[1]

    def _is_final(self, stamp: int, depth_stamp: int) -> bool:
        # A later depth frame could only be nearer if the chosen one is older than the
        # colour frame and no depth frame after the colour frame has arrived yet.
        return depth_stamp >= stamp or any(s >= stamp for s, _ in self._depths)


class DepthWatch:
    """Tells when depth has stopped coming (or never came), so colour goes on alone.

    Depth is absent when nobody publishes it, or once both `silence_s` seconds and `colors`
    colour frames have passed without a depth frame: a depth stream slower than colour, or a
    lock-step replay waiting long for a slow node, is not absence. Times are monotonic
    seconds, given by the caller.
    """

    def __init__(self, now: float, silence_s: float = 1.0, colors: int = 10):
        self._silence_s = silence_s
        self._colors = colors
        self._last_depth = now
        self._colors_since_depth = 0

    def depth_arrived(self, now: float) -> None:
        self._last_depth = now
        self._colors_since_depth = 0

    def color_arrived(self) -> None:
        self._colors_since_depth += 1

    def absent(self, now: float, count_depth_publishers: Callable[[], int]) -> bool:
        """`count_depth_publishers` asks the graph, which is not free: it is called only
        when no depth has come since the last colour frame."""
        if self._colors_since_depth == 0:
            return False
        return count_depth_publishers() == 0 or (self._colors_since_depth >= self._colors
                                                 and now - self._last_depth >= self._silence_s)

    def silent_for(self, now: float) -> float:
        return now - self._last_depth
