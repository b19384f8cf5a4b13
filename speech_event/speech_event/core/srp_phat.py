"""Azimuth of a sound source from a planar microphone array: SRP-PHAT, its confidence, the
loudness gate and circular smoothing. Pure numpy and scipy, no ROS: the node only wires it up.

The steered response is pyroomacoustics' SRP-PHAT (`pra.doa.algorithms['SRP']`) value for
value: the same frequency bins, pair terms and normalisation, so its confidence means the
same. It is computed as one matrix product instead of a Python loop over the grid, which
makes it fast enough for a fine grid; the peak is then refined between grid points.
Azimuths are REP-103 degrees: counter-clockwise from the array's x axis, in (-180, 180].
"""

from collections import deque
from dataclasses import dataclass
from itertools import combinations
from typing import Optional

import numpy as np

from speech_event.core.array_spectra import far_field_leads, hann, peak_confidence, stft
from speech_event.core.audio_input import rms

# pyroomacoustics' floor on spectral magnitudes before the phase transform
_PHAT_FLOOR = 1e-14


class SettingsError(ValueError):
    """Settings that cannot work; the message names the parameter at fault."""


@dataclass(frozen=True)
class SrpPhatSettings:
    """Named as the speech_localization parameters are, so errors name those."""

    sample_rate: int
    nfft: int
    angular_resolution: int     # candidate azimuths over 360 degrees
    freq_range_min: float       # Hz
    freq_range_max: float       # Hz
    speed_of_sound: float = 343.0

    def frequency_bins(self) -> np.ndarray:
        """The STFT bins in the band, chosen as pyroomacoustics does (upper one excluded)."""
        first, stop = (int(round(f / self.sample_rate * self.nfft))
                       for f in (self.freq_range_min, self.freq_range_max))
        return np.arange(first, stop)

    def check(self) -> None:
        nyquist = self.sample_rate / 2
        if self.freq_range_min >= self.freq_range_max:
            raise SettingsError(
                f"parameter 'freq_range_min' ({self.freq_range_min} Hz) must be below "
                f"'freq_range_max' ({self.freq_range_max} Hz)")
        if self.freq_range_max > nyquist:
            raise SettingsError(
                f"parameter 'freq_range_max' ({self.freq_range_max} Hz) is above the Nyquist "
                f"frequency {nyquist:g} Hz of 'sample_rate' {self.sample_rate} Hz")
        if self.frequency_bins().size == 0:
            raise SettingsError(
                f"parameters 'freq_range_min'/'freq_range_max' ({self.freq_range_min}-"
                f"{self.freq_range_max} Hz) hold no FFT bin of 'nfft' {self.nfft} "
                f"({self.sample_rate / self.nfft:g} Hz apart)")
        if self.angular_resolution < 3:
            raise SettingsError("parameter 'angular_resolution' must be 3 or more")


@dataclass(frozen=True)
class AzimuthEstimate:
    azimuth_deg: float
    confidence: float       # (peak - mean) / mean of the steered response


def wrap_degrees(angle_deg):
    """Angle(s) in (-180, 180]."""
    return 180.0 - np.mod(180.0 - np.asarray(angle_deg, dtype=float), 360.0)


class SrpPhat:
    """Steered response power with phase transform over azimuths all around the array."""

    def __init__(self, mic_positions: np.ndarray, settings: SrpPhatSettings):
        settings.check()
        self.settings = settings
        self.azimuths_deg = np.arange(settings.angular_resolution) * (
            360.0 / settings.angular_resolution)
        self._bins = settings.frequency_bins()
        # float32 like the audio, because scipy's single-precision FFT costs a quarter of
        # numpy's double-precision one here
        self._window = hann(settings.nfft, np.float32)
        first, second = (np.array(index) for index in
                         zip(*combinations(range(len(mic_positions)), 2)))
        self._pairs = (first, second)
        lead = far_field_leads(mic_positions, self.azimuths_deg, settings.speed_of_sound)
        omega = 2 * np.pi * self._bins * settings.sample_rate / settings.nfft
        delay = lead[:, second] - lead[:, first]                       # [azimuths, pairs]
        self._steering = np.exp(1j * delay[:, :, None] * omega).reshape(len(lead), -1)

    def stft(self, signals: np.ndarray) -> np.ndarray:
        """Hann-windowed STFT of `signals` [microphones, samples], half-overlapping frames
        that lie wholly inside the signal: [microphones, frames, nfft // 2 + 1]."""
        nfft = self.settings.nfft
        if signals.shape[1] < nfft:
            raise ValueError(f'{signals.shape[1]} samples per microphone, fewer than nfft '
                             f'{nfft}')
        return stft(signals, self._window)

    def steered_response(self, spectra: np.ndarray) -> np.ndarray:
        """Steered response per azimuth of an STFT [microphones, frames, frequencies]."""
        band = spectra[..., self._bins]
        phases = band / np.maximum(np.abs(band), _PHAT_FLOOR)
        first, second = self._pairs
        # Cross-power spectra, phase only, summed over the frames: [pairs, bins].
        cross = np.einsum('psk,psk->pk', phases[first], np.conj(phases[second]))
        response = (self._steering @ cross.reshape(-1)).real
        n_mics, n_frames, n_bins = phases.shape
        # pyroomacoustics adds the auto terms (all ones after PHAT), so the response is
        # never negative, then averages over frames, bins and pairs.
        return (2 * response + n_frames * n_mics * n_bins) / (n_frames * n_bins * len(first))

    def locate(self, signals: np.ndarray) -> AzimuthEstimate:
        spectrum = self.steered_response(self.stft(signals))
        peak, confidence = peak_confidence(spectrum)
        return AzimuthEstimate(refined_azimuth(self.azimuths_deg, spectrum, peak), confidence)


def refined_azimuth(azimuths_deg: np.ndarray, spectrum: np.ndarray, peak: int) -> float:
    """The peak of a parabola through the grid maximum and its two neighbours (circular)."""
    left, centre, right = spectrum[[peak - 1, peak, (peak + 1) % len(spectrum)]]
    curvature = left - 2 * centre + right
    offset = 0.5 * (left - right) / curvature if curvature < 0 else 0.0
    step = 360.0 / len(azimuths_deg)
    return float(wrap_degrees(azimuths_deg[peak] + offset * step))


class CircularSmoother:
    """Circular mean of the last `window` azimuths, so that 179 and -179 average to 180."""

    def __init__(self, window: int):
        self._recent = deque(maxlen=window)

    def add(self, azimuth_deg: float) -> float:
        self._recent.append(np.radians(azimuth_deg))
        angles = np.array(self._recent)
        return float(wrap_degrees(np.degrees(np.arctan2(np.sin(angles).sum(),
                                                        np.cos(angles).sum()))))

    def reset(self) -> None:
        self._recent.clear()


@dataclass(frozen=True)
class LocalizationResult:
    verdict: str                    # 'accepted', 'quiet', 'no_speech' or 'low_confidence'
    rms: float
    estimate: Optional[AzimuthEstimate] = None  # None when quiet or not speech
    azimuth_deg: Optional[float] = None         # what to publish: smoothed when enabled


class Localizer:
    """One window of audio in, a verdict out: gate on loudness, on speech (when told), locate,
    gate on confidence, smooth. Smoothing restarts whenever the sound stops (a window is
    rejected) or the audio was interrupted, so it never blends two separate sound events.

    With `whitened` (robot_noise_doa.WhitenedSrp), windows that are not speech are its noise
    to learn, each once the window after it is not speech either (a soft onset sounds like
    noise to the VAD for a while), and speech is located against that noise once enough is
    learned."""

    def __init__(self, srp: SrpPhat, intensity_threshold: float,
                 confidence_threshold: float, smoothing_window: Optional[int],
                 whitened=None):
        self._srp = srp
        self.intensity_threshold = intensity_threshold
        self.confidence_threshold = confidence_threshold
        self._smoother = CircularSmoother(smoothing_window) if smoothing_window else None
        self._whitened = whitened
        self._unsettled_noise: Optional[np.ndarray] = None

    def process(self, signals: np.ndarray, continues_previous: bool,
                speech: Optional[bool] = None) -> LocalizationResult:
        """`speech`: whether the VAD heard speech in the window (None: no VAD, every window
        loud enough is located)."""
        if self._smoother and not continues_previous:
            self._smoother.reset()
        if not continues_previous:
            self._unsettled_noise = None
        level = rms(signals)
        if speech is False:
            self._learn_noise(signals)
            return self._rejected('no_speech', level)
        self._unsettled_noise = None
        if level < self.intensity_threshold:
            return self._rejected('quiet', level)
        estimate = self._whitened.locate(signals) if self._whitened is not None else None
        if estimate is None:
            estimate = self._srp.locate(signals)
        if estimate.confidence < self.confidence_threshold:
            return self._rejected('low_confidence', level, estimate)
        azimuth = (self._smoother.add(estimate.azimuth_deg) if self._smoother
                   else estimate.azimuth_deg)
        return LocalizationResult('accepted', level, estimate, azimuth)

    def _learn_noise(self, signals: np.ndarray) -> None:
        if self._whitened is None:
            return
        if self._unsettled_noise is not None:
            self._whitened.noise.observe(self._unsettled_noise)
        self._unsettled_noise = signals

    def _rejected(self, verdict: str, level: float,
                  estimate: Optional[AzimuthEstimate] = None) -> LocalizationResult:
        if self._smoother:
            self._smoother.reset()
        return LocalizationResult(verdict, level, estimate)
