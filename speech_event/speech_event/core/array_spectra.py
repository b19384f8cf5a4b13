"""What the array's direction finders and beamformers share: the Hann-windowed STFT, the
per-frequency spatial covariance, a far source's lead at each microphone and its phase,
and a response's peak with its confidence. Pure numpy and scipy, no ROS.

Used by srp_phat (SRP-PHAT), noise_covariance (the learned noise), beamformer (delay-and-sum
and MVDR) and robot_noise_doa (the whitened response).
"""

from typing import Tuple

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.fft import rfft


def hann(nfft: int, dtype=np.float32) -> np.ndarray:
    """The periodic Hann window, as for an STFT (its half-overlapping copies sum to one)."""
    return np.hanning(nfft + 1)[:-1].astype(dtype)


def stft(signals: np.ndarray, window: np.ndarray) -> np.ndarray:
    """STFT of `signals` [microphones, n] over half-overlapping frames that lie wholly inside
    it: [microphones, frames, len(window) // 2 + 1]; no frame when n < len(window)."""
    nfft = len(window)
    if signals.shape[1] < nfft:
        return np.zeros((signals.shape[0], 0, nfft // 2 + 1), complex)
    frames = sliding_window_view(signals, nfft, axis=1)[:, ::nfft // 2]
    return rfft(frames * window, axis=-1)


def spatial_covariance(spectra: np.ndarray) -> np.ndarray:
    """Per-frequency spatial covariance of [mics, frames, bins], averaged over the frames:
    [bins, mics, mics]."""
    return np.einsum('itf,jtf->fij', spectra, spectra.conj()) / spectra.shape[1]


def far_field_leads(positions: np.ndarray, azimuths_deg: np.ndarray,
                    speed_of_sound: float) -> np.ndarray:
    """How much earlier each microphone hears a far source in each horizontal direction,
    seconds: [azimuths, microphones]."""
    azimuths = np.radians(np.asarray(azimuths_deg, float))
    directions = np.column_stack([np.cos(azimuths), np.sin(azimuths), np.zeros_like(azimuths)])
    return directions @ np.asarray(positions, float).T / speed_of_sound


def steering_vectors(frequencies_hz: np.ndarray, leads_s: np.ndarray) -> np.ndarray:
    """A far source's phase at each microphone, [azimuths, frequencies, microphones]."""
    return np.exp(2j * np.pi * frequencies_hz[None, :, None] * leads_s[:, None, :])


def peak_confidence(response: np.ndarray) -> Tuple[int, float]:
    """The index of a response's peak over the directions, and (peak - mean) / mean."""
    peak = int(np.argmax(response))
    mean = float(response.mean())
    return peak, (float(response[peak]) - mean) / mean
