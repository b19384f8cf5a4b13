"""Polyphase resampling of an audio stream block by block, equal to resampling it whole.

Resampling each message on its own (`resample_poly(block, ...)`) treats every block edge as
the end of the signal: the filter sees zeros there and each edge gets a click. Here the input
history the filter still needs is carried from one block to the next, so the concatenated
outputs equal `scipy.signal.resample_poly` of the concatenated inputs; only the last few
output samples wait for the next block (the filter's look-ahead, 30 input samples for
48 kHz -> 16 kHz, i.e. 0.6 ms).
"""

from math import gcd

import numpy as np
from scipy.signal import firwin, upfirdn


class StreamingResampler:

    def __init__(self, input_rate: int, output_rate: int):
        common = gcd(input_rate, output_rate)
        self.up, self.down = output_rate // common, input_rate // common
        # The filter resample_poly designs, padded as it pads it so that output sample m is
        # centred on input time m * down / up.
        max_rate = max(self.up, self.down)
        half_len = 10 * max_rate
        pre_pad = self.down - half_len % self.down
        self._first_output = (half_len + pre_pad) // self.down
        if self.up != self.down:
            taps = firwin(2 * half_len + 1, 1.0 / max_rate, window=('kaiser', 5.0)) * self.up
            self._taps = np.concatenate([np.zeros(pre_pad), taps])
        self.reset()

    def reset(self) -> None:
        """Start a new stream (after a gap): the next block is treated as time zero."""
        self._history = np.zeros(0)
        self._history_start = 0               # stream index of _history[0], a multiple of down
        self._received = 0                    # input samples taken so far
        self._next_output = self._first_output

    def process(self, block: np.ndarray) -> np.ndarray:
        """Resample the next block of the stream; returns the output samples now complete."""
        if self.up == self.down:
            return np.array(block, np.float32)
        self._history = np.concatenate([self._history, np.asarray(block, np.float64)])
        self._received += len(block)
        # Output j is complete once its newest input sample, floor(j * down / up), has come.
        last_output = (self._received * self.up - 1) // self.down
        if last_output < self._next_output:
            return np.zeros(0, np.float32)
        # _history starts on a multiple of `down`, so upfirdn's output grid over it is the
        # whole stream's grid shifted by a whole number of outputs.
        offset = self._history_start * self.up // self.down
        filtered = upfirdn(self._taps, self._history, self.up, self.down)
        output = filtered[self._next_output - offset:last_output + 1 - offset]
        self._next_output = last_output + 1
        self._drop_history_no_longer_needed()
        return output.astype(np.float32)

    def _drop_history_no_longer_needed(self) -> None:
        # The oldest input the next output reads, rounded down to a multiple of `down`.
        oldest = -(-(self._next_output * self.down - len(self._taps) + 1) // self.up)
        keep_from = max(self._history_start, oldest // self.down * self.down)
        self._history = self._history[keep_from - self._history_start:]
        self._history_start = keep_from
