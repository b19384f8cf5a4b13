"""Warnings about recurring input problems, throttled per kind of problem.

rclpy throttles per call site, so one site reporting many kinds of bad input would show only
the first; here each kind (its message with the numbers taken out) gets its own period, and
the next report says how many were not shown.
"""

import re
import time
from typing import Dict, Tuple


class ProblemLog:

    def __init__(self, logger, period_s: float = 5.0):
        self._logger = logger
        self._period_s = period_s
        self._kinds: Dict[str, Tuple[float, int]] = {}   # kind -> (last shown, not shown)

    def warn(self, message: str) -> None:
        kind = re.sub(r'[-+]?\d[\d.]*', '#', message)
        now = time.monotonic()
        last, unshown = self._kinds.get(kind, (-self._period_s, 0))
        if now - last < self._period_s:
            self._kinds[kind] = (last, unshown + 1)
            return
        suffix = f' ({unshown} more like this in the last {now - last:.0f} s)' if unshown else ''
        self._logger.warning(message + suffix)
        self._kinds[kind] = (now, 0)
