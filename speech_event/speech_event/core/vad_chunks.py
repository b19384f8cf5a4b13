"""An audio stream at its input rate as Silero VAD's 32 ms chunks at 16 kHz: resampled block
by block (equal to resampling it whole) and cut into chunks, the remainder carried over to
the next block. The recognizer's front end and the localizer's speech gate cut their streams
alike, so their chunks fall on the same stream positions."""

from typing import List

import numpy as np

from speech_event.core.silero_vad import CHUNK_SAMPLES, SAMPLE_RATE
from speech_event.core.streaming_resampler import StreamingResampler


class VadChunks:

    def __init__(self, input_rate: int):
        self._resampler = StreamingResampler(input_rate, SAMPLE_RATE)
        self.reset()

    def reset(self) -> None:
        """A new stream (after a gap): nothing carried over."""
        self._resampler.reset()
        self._pending = np.zeros(0, np.float32)

    def push(self, samples: np.ndarray) -> List[np.ndarray]:
        """The next block at the input rate; the chunks it completed, in order."""
        self._pending = np.concatenate([self._pending, self._resampler.process(samples)])
        n_chunks = len(self._pending) // CHUNK_SAMPLES
        chunks = [self._pending[k * CHUNK_SAMPLES:(k + 1) * CHUNK_SAMPLES]
                  for k in range(n_chunks)]
        self._pending = self._pending[n_chunks * CHUNK_SAMPLES:]
        return chunks
