"""Warnings about recurring input problems, throttled per kind of problem.

rclpy throttles per call site, so one site reporting many kinds of bad input would show only
the first; here each kind (its message with the numbers taken out) gets its own period, and
the next report says how many were not shown. An unexpected exception (a bug, not bad input)
gets its traceback once per code place, then throttled one-line reports.
"""

import re
import time
import traceback
from typing import Dict, Set, Tuple


class ProblemLog:

    def __init__(self, logger, period_s: float = 5.0):
        self._logger = logger
        self._period_s = period_s
        self._kinds: Dict[str, Tuple[float, int]] = {}   # kind -> (last shown, not shown)
        self._failures_shown: Set[Tuple[str, str, int]] = set()   # (type, file, line)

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

    def failure(self, error: Exception, what: str) -> None:
        """`what` ("processing a frame") raised `error` and the node goes on: the traceback
        the first time this code place fails, a throttled line after that."""
        innermost = traceback.extract_tb(error.__traceback__)[-1]
        place = (type(error).__name__, innermost.filename, innermost.lineno)
        if place in self._failures_shown:
            self.warn(f'{what} failed again: {type(error).__name__}: {error}')
            return
        self._failures_shown.add(place)
        trace = ''.join(traceback.format_exception(type(error), error, error.__traceback__,
                                                   limit=8))
        self._logger.error(f'{what} failed; the node goes on with the next one:\n{trace}')
