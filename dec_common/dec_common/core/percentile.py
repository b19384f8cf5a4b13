"""The percentile the nodes' /diagnostics and the benchmarks report: the sample at rank
fraction * (n - 1), not interpolated, so a reported p95 is a latency that really occurred."""

import math
from typing import Iterable


def percentile(samples: Iterable[float], fraction: float) -> float:
    """The `fraction` (0-1) percentile of `samples`; NaN when there are none."""
    ordered = sorted(samples)
    return ordered[int(fraction * (len(ordered) - 1))] if ordered else math.nan
