"""Which REP-155 ids have their per-id topics now: an id gets them when it first appears
and loses them once it has been absent for longer than a grace period, so that an id
missing from a frame or two (a detector miss) keeps its topics and subscribers."""

from typing import Dict, Iterable, List, Tuple


class IdRegistry:

    def __init__(self, grace_s: float):
        self._grace_s = grace_s
        self._last_seen: Dict[str, float] = {}

    @property
    def ids(self) -> List[str]:
        return sorted(self._last_seen)

    def update(self, present: Iterable[str], now_s: float) -> Tuple[List[str], List[str]]:
        """Record the ids present at `now_s` (seconds, any clock that does not go back);
        returns (appeared, expired): ids new to the registry, and ids dropped from it."""
        present = list(present)
        appeared = sorted(i for i in set(present) if i not in self._last_seen)
        for rep_id in present:
            self._last_seen[rep_id] = now_s
        expired = sorted(i for i, seen in self._last_seen.items()
                         if now_s - seen > self._grace_s)
        for rep_id in expired:
            del self._last_seen[rep_id]
        return appeared, expired
