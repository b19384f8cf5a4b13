"""Header stamps of generated AudioBuffers, as naoqi_driver gives them: the time each buffer
reaches the driver, i.e. after its last sample.

- 'exact': at the instant the last sample was recorded, no delay;
- 'naoqi': plus what a real driver adds: a transport delay that jitters by a few ms (now
  and then tens of ms), and occasional late bursts, where one buffer is held up by 100-300
  ms and those recorded meanwhile arrive right behind it. No sample is ever lost.

The true time of a buffer's first sample stays start_ns + k * CHUNK / FS: the ground truth
the nodes' stamps are judged against.
"""

from typing import List

import numpy as np

STAMPINGS = ('exact', 'naoqi')
BASE_DELAY_S = 0.002
JITTER_MEAN_S = 0.004          # exponential: most within a few ms
LONG_JITTER = (0.05, 0.02, 0.045)   # probability, range (s) of a tens-of-ms delay
BURST = (0.01, 0.1, 0.3)            # probability per buffer (one in 8.5 s), hold-up range (s)
BURST_SPACING_S = 0.0002            # buffers of a burst, back to back


def arrival_stamps(n_buffers: int, buffer_s: float, start_ns: int, stamping: str,
                   seed: int = 0) -> List[int]:
    """Stamps (ns) of `n_buffers` consecutive buffers of `buffer_s` seconds each, the first
    recorded from `start_ns` on."""
    if stamping not in STAMPINGS:
        raise ValueError(f'stamping {stamping!r}: one of {", ".join(STAMPINGS)}')
    ends_s = (np.arange(n_buffers) + 1) * buffer_s
    if stamping == 'naoqi':
        rng = np.random.default_rng(seed)
        delay = BASE_DELAY_S + rng.exponential(JITTER_MEAN_S, n_buffers)
        long_probability, long_low, long_high = LONG_JITTER
        delayed = rng.random(n_buffers) < long_probability
        delay[delayed] += rng.uniform(long_low, long_high, delayed.sum())
        arrivals = ends_s + delay
        burst_probability, hold_low, hold_high = BURST
        for k in np.flatnonzero(rng.random(n_buffers) < burst_probability):
            arrivals[k] += rng.uniform(hold_low, hold_high)
        # a buffer never overtakes the one before it: held-up buffers come as a burst
        for k in range(1, n_buffers):
            arrivals[k] = max(arrivals[k], arrivals[k - 1] + BURST_SPACING_S)
        ends_s = arrivals
    return [start_ns + round(t * 1e9) for t in ends_s]
