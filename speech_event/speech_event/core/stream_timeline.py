"""When a sample of the front end's 16 kHz stream was recorded.

The segmenter and the joiner count positions in the resampled stream since the front end was
last reset; the stream clock gives each input buffer the time of its first sample. Position
p of the resampled stream is input sample p * input_rate / output_rate (the resampler is
aligned so: see streaming_resampler), so its time is that of the buffer holding that input
sample plus the samples before it in the buffer. Buffers carry their own start times, so a
stamp jitter or a clock re-fit between buffers shifts only the samples of later buffers.

Plain Python; the node feeds it the clock readings and asks for the times of an utterance.
"""

import bisect
from typing import List

NS_PER_S = 1_000_000_000


class StreamTimeline:

    def __init__(self, input_rate: int, output_rate: int, keep_s: float):
        """keep_s: how far back from the newest buffer positions can still be timed."""
        self._input_rate = input_rate
        self._output_rate = output_rate
        self._keep_samples = round(keep_s * input_rate)
        self.reset()

    def reset(self) -> None:
        """A new stream (the front end was reset): positions count from 0 again."""
        self._first_samples: List[int] = []   # input sample index of each buffer's first
        self._start_ns: List[int] = []        # and its time
        self._received = 0

    def add_buffer(self, start_ns: int, n_samples: int) -> None:
        """The next input buffer, its first sample at `start_ns`, before it is pushed on."""
        self._first_samples.append(self._received)
        self._start_ns.append(start_ns)
        self._received += n_samples
        oldest_kept = self._received - self._keep_samples
        drop = bisect.bisect_right(self._first_samples, oldest_kept) - 1
        if drop > 0:
            del self._first_samples[:drop], self._start_ns[:drop]

    def time_ns(self, position: int) -> int:
        """The time of position `position` (output samples since the reset). Positions
        before the oldest buffer kept are timed from it at the nominal rate."""
        if not self._start_ns:
            raise ValueError('no buffer has been added since the stream began')
        input_sample = position * self._input_rate / self._output_rate
        k = max(0, bisect.bisect_right(self._first_samples, input_sample) - 1)
        offset = input_sample - self._first_samples[k]
        return self._start_ns[k] + round(offset * NS_PER_S / self._input_rate)
