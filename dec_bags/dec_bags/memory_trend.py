"""The soak's memory verdict from resident-memory samples: growth from the end of warm-up to
the end, and the least-squares slope after warm-up, so that a leak fails and a one-off
warm-up step does not.

Plain Python and numpy; soak.py takes the samples.
"""

from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

GROWTH_BOUND_PCT = 5.0          # warm -> final
# per minute after warm-up, of the warm size: 5 % over 10 minutes. It fails a leak in a soak
# too short for the leak to have grown 5 %.
SLOPE_BOUND_PCT_PER_MIN = 0.5


@dataclass(frozen=True)
class MemoryTrend:
    warm_up_s: float            # when warm was taken (seconds since the first loop began)
    warm_mb: float
    final_mb: float
    growth_pct: float
    slope_mb_per_min: float     # least squares over the samples from warm-up on
    samples_after_warm_up: int

    @property
    def slope_pct_per_min(self) -> float:
        return 100 * self.slope_mb_per_min / self.warm_mb

    @property
    def healthy(self) -> bool:
        return (self.growth_pct < GROWTH_BOUND_PCT
                and self.slope_pct_per_min < SLOPE_BOUND_PCT_PER_MIN)


def memory_trend(samples: Sequence[Tuple[float, float]], warm_up_s: float) -> MemoryTrend:
    """`samples`: (seconds since the soak began, resident MB), in time order, one at the end
    of each loop. Warm is the first sample at or after `warm_up_s` (the last one when the
    soak was shorter); the slope needs two samples from there on (0 with fewer)."""
    if not samples:
        raise ValueError('no memory sample was taken')
    times = np.array([t for t, _ in samples], dtype=float)
    sizes = np.array([mb for _, mb in samples], dtype=float)
    warm = int(np.searchsorted(times, warm_up_s))
    warm = min(warm, len(samples) - 1)
    after_t, after_mb = times[warm:], sizes[warm:]
    slope = float(np.polyfit(after_t / 60, after_mb, 1)[0]) if len(after_t) >= 2 else 0.0
    return MemoryTrend(
        warm_up_s=float(times[warm]), warm_mb=float(sizes[warm]), final_mb=float(sizes[-1]),
        growth_pct=float(100 * (sizes[-1] - sizes[warm]) / sizes[warm]),
        slope_mb_per_min=slope, samples_after_warm_up=len(after_t))
