"""The microphone array's recent audio, and delay-and-sum beamforming of an utterance towards
its speaker. Pure numpy and scipy, no ROS.

Whisper on one microphone hears the fan as loud as the array does. Steering the four
microphones at the speaker and averaging them keeps the speech and averages the parts of the
noise that differ between microphones down (about +6 dB for Pepper's fan as the bags give it,
one independent copy at each microphone; a coherent source inside the head gains less, see
issue 24). The speaker's direction comes from the utterance itself: SRP-PHAT over its audio
(the same steered response as speech_localization's), so no other node is needed.

`ArrayRecorder` keeps the array's audio resampled to the recognizer's rate, addressed by the
same stream positions as the front end's reference channel (both resample the same blocks
with the same filter from the same reset), so an utterance's span can be taken back out.
"""

from collections import deque
from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.fft import irfft, rfft, rfftfreq

from speech_event.core.srp_phat import SrpPhat, SrpPhatSettings
from speech_event.core.streaming_resampler import StreamingResampler

# SRP-PHAT over an utterance at 16 kHz: 32 ms frames, 5 degree grid (refined between
# points), the band where Pepper's 7 cm array resolves direction and speech has its energy.
DIRECTION_NFFT = 512
DIRECTION_GRID = 72
DIRECTION_BAND_HZ = (500.0, 4000.0)


class ArrayRecorder:
    """The last `capacity_s` (or a little more) of every microphone at `output_rate`, by
    stream position."""

    def __init__(self, n_microphones: int, input_rate: int, output_rate: int,
                 capacity_s: float):
        self._resamplers = [StreamingResampler(input_rate, output_rate)
                            for _ in range(n_microphones)]
        self._capacity = round(capacity_s * output_rate)
        self.reset()

    def reset(self) -> None:
        """A new stream, with the front end's: positions count from 0 again."""
        for resampler in self._resamplers:
            resampler.reset()
        self._blocks = deque()          # (stream position, [microphones, n], complete)
        self._end = 0                   # stream position after the last block

    def push(self, block: np.ndarray, complete: bool = True) -> None:
        """The next block at the input rate, [microphones, n]; `complete` False marks a
        block in which some microphones were missing (their rows zeros)."""
        resampled = np.stack([r.process(row) for r, row in zip(self._resamplers, block)])
        self._blocks.append((self._end, resampled, complete))
        self._end += resampled.shape[1]
        while self._blocks and self._blocks[0][0] + self._blocks[0][1].shape[1] \
                <= self._end - self._capacity:
            self._blocks.popleft()

    def span(self, start: int, end: int) -> Optional[np.ndarray]:
        """Stream positions [start, end) of every microphone, [microphones, n]; None when
        they are no longer (or not yet) held, or a microphone was missing in them."""
        if not self._blocks or start < self._blocks[0][0] or end > self._end:
            return None
        parts = []
        for position, samples, complete in self._blocks:
            if position + samples.shape[1] <= start or position >= end:
                continue
            if not complete:
                return None
            parts.append(samples[:, max(0, start - position):end - position])
        return np.concatenate(parts, axis=1)


@dataclass(frozen=True)
class Beamformed:
    audio: np.ndarray          # float32 mono
    azimuth_deg: float         # the direction steered at
    confidence: float          # SRP-PHAT's (peak - mean) / mean


class DelayAndSum:
    """Steer the array at the loudest direction of an utterance and average it."""

    def __init__(self, positions: np.ndarray, sample_rate: int, speed_of_sound: float = 343.0):
        self._positions = np.asarray(positions, dtype=float)
        self._rate = sample_rate
        self._speed = speed_of_sound
        self._srp = SrpPhat(self._positions, SrpPhatSettings(
            sample_rate, DIRECTION_NFFT, DIRECTION_GRID, *DIRECTION_BAND_HZ, speed_of_sound))

    def __call__(self, signals: np.ndarray) -> Beamformed:
        """`signals` [microphones, n] (n of at least DIRECTION_NFFT samples)."""
        estimate = self._srp.locate(signals)
        return Beamformed(self.steer(signals, estimate.azimuth_deg), estimate.azimuth_deg,
                          estimate.confidence)

    def steer(self, signals: np.ndarray, azimuth_deg: float) -> np.ndarray:
        """The microphones aligned on a far source at `azimuth_deg` and averaged (each is
        delayed by how much earlier it hears that direction, in the frequency domain)."""
        azimuth = np.radians(azimuth_deg)
        direction = np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
        lead_s = self._positions @ direction / self._speed
        n = signals.shape[1]
        omega = 2 * np.pi * rfftfreq(n, 1.0 / self._rate)
        aligned = rfft(signals, axis=1) * np.exp(-1j * omega[None, :] * lead_s[:, None])
        return irfft(aligned.mean(axis=0), n).astype(np.float32)
