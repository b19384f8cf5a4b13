"""The microphone array's recent audio, and beamforming of an utterance towards its
speaker. Pure numpy and scipy, no ROS.

Whisper on one microphone hears the fan as loud as the array does. `Mvdr` (the node's
default) learns the noise's spatial statistics (a 4 x 4 cross-spectral matrix per
frequency) from the utterance's own lead-in, the pre-speech buffer, which is noise only;
finds the speaker where the noise-whitened response is strongest; and passes that direction
undistorted while minimising everything else. Pepper's fan sits inside the head: one
coherent source a few centimetres from all four microphones, which SRP-PHAT steers at and
averaging hardly removes, but which MVDR nulls. `DelayAndSum` steers at SRP-PHAT's loudest
direction (speech_localization's steered response) and averages: about +6 dB against a fan
heard as independent copies, as the generated bags had it before the in-head fan model.

`ArrayRecorder` keeps the array's audio resampled to the recognizer's rate, addressed by the
same stream positions as the front end's reference channel (both resample the same blocks
with the same filter from the same reset), so an utterance's span can be taken back out.
"""

from collections import deque
from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.fft import irfft, rfft, rfftfreq

from speech_event.core.array_spectra import (far_field_leads, hann, peak_confidence,
                                            spatial_covariance, steering_vectors, stft)
from speech_event.core.noise_covariance import (NoiseCovariance, regularised_inverse,
                                                whitened_response)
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

    @property
    def end(self) -> int:
        """The stream position after the last sample pushed."""
        return self._end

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
        lead_s = far_field_leads(self._positions, [azimuth_deg], self._speed)[0]
        n = signals.shape[1]
        omega = 2 * np.pi * rfftfreq(n, 1.0 / self._rate)
        aligned = rfft(signals, axis=1) * np.exp(-1j * omega[None, :] * lead_s[:, None])
        return irfft(aligned.mean(axis=0), n).astype(np.float32)


# MVDR: 32 ms frames, half overlapping (a Hann window, which sums to a constant at that hop),
# the noise's spatial statistics from the utterance's lead-in, diagonal loading for the
# few frames there are, and directions every 5 degrees.
MVDR_NFFT = 512
MVDR_LOADING = 1e-2


class Mvdr:
    """Minimum-variance distortionless response towards the speaker, against the noise of
    the utterance's own lead-in (the pre-speech buffer: noise only, just before the
    speech). The speaker's direction is where the noise-whitened array response is
    strongest, so a fan inside the head (coherent, loud, always there) is neither steered
    at nor passed, as HARK's GEVD-MUSIC whitens by the robot's own noise."""

    def __init__(self, positions: np.ndarray, sample_rate: int, speed_of_sound: float = 343.0):
        self._window = hann(MVDR_NFFT, np.float32)
        frequencies = rfftfreq(MVDR_NFFT, 1.0 / sample_rate)
        self.azimuths_deg = np.arange(DIRECTION_GRID) * (360.0 / DIRECTION_GRID)
        self._steering = steering_vectors(          # [azimuths, frequencies, mics]
            frequencies, far_field_leads(positions, self.azimuths_deg, speed_of_sound))
        low, high = DIRECTION_BAND_HZ
        self._band = (frequencies >= low) & (frequencies < high)

    def __call__(self, signals: np.ndarray, noise_samples: int,
                 noise: Optional[np.ndarray] = None) -> Beamformed:
        """`signals` [microphones, n]; its first `noise_samples` are noise only. `noise`, the
        noise's covariance [bins, mics, mics] learned over a longer time, replaces them."""
        weights, azimuth_deg, confidence = self.weights(signals, noise_samples, noise)
        return Beamformed(self.apply(weights, signals), azimuth_deg, confidence)

    def weights(self, signals: np.ndarray, noise_samples: int,
                noise: Optional[np.ndarray] = None):
        """The MVDR weights [bins, microphones], the speaker's azimuth and its confidence."""
        spectra = self._stft(signals)                                  # [mics, frames, bins]
        if noise is None:
            noise_frames = max(1, (noise_samples - MVDR_NFFT) // (MVDR_NFFT // 2) + 1)
            noise = spatial_covariance(spectra[:, :noise_frames])
        inverse = regularised_inverse(noise, MVDR_LOADING)
        azimuth, confidence = self._direction(inverse, spatial_covariance(spectra))
        steering = self._steering[azimuth]                             # [bins, mics]
        numerator = np.einsum('fij,fj->fi', inverse, steering)
        weights = numerator / np.einsum('fi,fi->f', steering.conj(), numerator)[:, None]
        return weights, float(self.azimuths_deg[azimuth]), confidence

    def apply(self, weights: np.ndarray, signals: np.ndarray) -> np.ndarray:
        """The weights' output for `signals` [microphones, n]: float32 mono."""
        output = np.einsum('fm,mtf->tf', weights.conj(), self._stft(signals))
        return self._istft(output, signals.shape[1])

    def _direction(self, inverse: np.ndarray, everything: np.ndarray):
        """The azimuth where the noise-whitened response is strongest over the band, and its
        (peak - mean) / mean."""
        return peak_confidence(whitened_response(
            self._steering[:, self._band], inverse[self._band], everything[self._band]))

    def _stft(self, signals: np.ndarray) -> np.ndarray:
        # padded by a hop before and a frame after, so that the overlap-add covers it all
        hop = MVDR_NFFT // 2
        return stft(np.pad(signals, ((0, 0), (hop, MVDR_NFFT))), self._window)

    def _istft(self, spectra: np.ndarray, n: int) -> np.ndarray:
        """Overlap-add of the frames (the Hann windows at half overlap sum to one)."""
        hop = MVDR_NFFT // 2
        frames = irfft(spectra, MVDR_NFFT, axis=-1)
        output = np.zeros(hop * (len(frames) + 1))
        for k, frame in enumerate(frames):
            output[k * hop:k * hop + MVDR_NFFT] += frame
        return output[hop:hop + n].astype(np.float32)


# Noise learned between utterances is used once it holds this much (about 60 frames).
MIN_LEARNED_NOISE_S = 1.0


class ArrayBeamformer:
    """The node's choice: MVDR against the noise learned between utterances, or where not
    enough has been yet, against the utterance's own lead-in; where neither is there, none
    (None: the caller hears one microphone; averaging would keep a fan inside the head)."""

    def __init__(self, positions: np.ndarray, sample_rate: int, mvdr: bool,
                 time_constant_s: float = 30.0):
        self._mvdr = Mvdr(positions, sample_rate) if mvdr else None
        self._delay_and_sum = DelayAndSum(positions, sample_rate)
        self.noise = NoiseCovariance(len(positions), MVDR_NFFT, sample_rate, time_constant_s) \
            if mvdr else None

    def __call__(self, signals: np.ndarray, noise_samples: int) -> Optional[Beamformed]:
        if self._mvdr is None:
            return self._delay_and_sum(signals)
        if self.noise.noise_s >= MIN_LEARNED_NOISE_S:
            return self._mvdr(signals, noise_samples, self.noise.matrix())
        if noise_samples >= MVDR_NFFT:
            return self._mvdr(signals, noise_samples)
        return None
