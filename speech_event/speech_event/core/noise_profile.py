"""The robot's noise profile: what `scripts/make_noise_profile` writes and the denoiser reads.

One format, written and read here only, so the two can never disagree. The file is a .npy
float32 array of shape [2, n]: row 0 the frequencies in Hz, evenly spaced from 0 to the
Nyquist frequency of the audio it describes (so the file says its own sample rate and
resolution), row 1 the noise's amplitude spectral density there (full scale 1.0 per
square-root Hz, one-sided; Welch's estimate, Hann windows of PROFILE_NFFT samples).
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks, medfilt, welch

PROFILE_NFFT = 2048            # 7.8 Hz resolution at 16 kHz: fine enough to find the fan's tones
MIN_PROFILE_SECONDS = 0.5


class NoiseProfileError(ValueError):
    """A profile that cannot be used; the message names the file and what is wrong."""


@dataclass(frozen=True)
class NoiseProfile:
    frequencies: np.ndarray    # Hz, 0 .. sample_rate / 2
    amplitude: np.ndarray      # full scale per sqrt(Hz)

    @property
    def sample_rate(self) -> int:
        return int(round(2 * self.frequencies[-1]))

    @property
    def psd(self) -> np.ndarray:
        """One-sided power spectral density (full scale squared per Hz)."""
        return self.amplitude.astype(np.float64) ** 2

    def band_mean_psd(self, centres_hz: np.ndarray, width_hz: float) -> np.ndarray:
        """The PSD averaged over a band of `width_hz` around each centre (an FFT bin)."""
        cumulative = np.concatenate([[0.0], np.cumsum(
            0.5 * (self.psd[1:] + self.psd[:-1]) * np.diff(self.frequencies))])
        low = np.clip(centres_hz - width_hz / 2, 0.0, self.frequencies[-1])
        high = np.clip(centres_hz + width_hz / 2, 0.0, self.frequencies[-1])
        integral = np.interp(high, self.frequencies, cumulative) - \
            np.interp(low, self.frequencies, cumulative)
        return integral / np.maximum(high - low, 1e-9)

    def tonal_peaks(self, min_prominence_db: float, low_hz: float, high_hz: float,
                    max_count: int) -> np.ndarray:
        """Frequencies of the narrow peaks standing out of the noise floor (a fan's harmonics),
        strongest first."""
        level_db = 10 * np.log10(self.psd + 1e-20)
        resolution = self.frequencies[1]
        floor_db = medfilt(level_db, 2 * int(60.0 / resolution) + 1)   # ~120 Hz wide
        peaks, properties = find_peaks(level_db - floor_db, height=min_prominence_db)
        in_band = (self.frequencies[peaks] >= low_hz) & (self.frequencies[peaks] <= high_hz)
        peaks, heights = peaks[in_band], properties['peak_heights'][in_band]
        return self.frequencies[peaks[np.argsort(-heights)][:max_count]]


def compute_noise_profile(samples: np.ndarray, sample_rate: int) -> NoiseProfile:
    """The profile of a noise recording (mono, float, full scale 1.0, at `sample_rate`)."""
    samples = np.asarray(samples, np.float64)
    if len(samples) < MIN_PROFILE_SECONDS * sample_rate:
        raise NoiseProfileError(f'{len(samples) / sample_rate:.2f} s of noise is too little for '
                                f'a profile; record at least {MIN_PROFILE_SECONDS} s')
    frequencies, psd = welch(samples - samples.mean(), sample_rate, window='hann',
                             nperseg=PROFILE_NFFT, scaling='density')
    return NoiseProfile(frequencies.astype(np.float32), np.sqrt(psd).astype(np.float32))


def save_noise_profile(profile: NoiseProfile, path: Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'wb') as stream:      # np.save would append .npy to other names
        np.save(stream, np.stack([profile.frequencies, profile.amplitude]).astype(np.float32))


def load_noise_profile(path: Path, sample_rate: int) -> NoiseProfile:
    """Read and check a profile for audio at `sample_rate`; NoiseProfileError if unusable."""
    path = Path(path)
    if not path.is_file():
        raise NoiseProfileError(f'noise profile {path} does not exist; make one with '
                                'scripts/make_noise_profile')
    try:
        table = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise NoiseProfileError(f'noise profile {path} is not a .npy array: {error}') from None
    if table.ndim != 2 or table.shape[0] != 2 or table.shape[1] < 3 \
            or not np.issubdtype(table.dtype, np.floating):
        raise NoiseProfileError(
            f'noise profile {path} has shape {table.shape} ({table.dtype}); expected a float '
            '[2, n] array of frequencies and amplitudes, as scripts/make_noise_profile writes')
    frequencies, amplitude = table
    spacing = np.diff(frequencies)
    if frequencies[0] != 0 or not np.allclose(spacing, spacing[0], rtol=1e-4) or spacing[0] <= 0:
        raise NoiseProfileError(f'noise profile {path}: row 0 is not evenly spaced frequencies '
                                'from 0 Hz')
    if not (np.all(np.isfinite(amplitude)) and np.all(amplitude >= 0)):
        raise NoiseProfileError(f'noise profile {path}: amplitudes must be finite and >= 0')
    profile = NoiseProfile(frequencies, amplitude)
    if profile.sample_rate != sample_rate:
        raise NoiseProfileError(
            f'noise profile {path} describes {profile.sample_rate} Hz audio; the recogniser '
            f'works at {sample_rate} Hz (remake it with scripts/make_noise_profile)')
    return profile
