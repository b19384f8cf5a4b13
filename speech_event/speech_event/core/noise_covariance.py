"""The robot's own noise as the array hears it: a per-frequency cross-spectral matrix
(microphones x microphones), learned from audio the VAD calls non-speech and forgotten
slowly. Pure numpy and scipy, no ROS; speech_recognition (MVDR) and speech_localization
(noise-whitened SRP-PHAT) each keep one at their own rate and FFT size.

Pepper's fan sits inside the head: one coherent source from a fixed place, always there.
An utterance's own lead-in holds a second of it at most; the noise between utterances holds
minutes, so the matrix is well conditioned and the fan's direction sharply defined. A
multichannel recording of the robot with nobody speaking (audio_recorder's WAV) can seed it,
so that the first utterance after start-up is already heard against the robot's noise.

`NoiseLearner` decides which audio is noise: chunks scored below the VAD's silence threshold
outside any segment, committed only once `settle_samples` more noise has followed them
(Silero scores a soft onset low for a while, so the chunks just before speech are not
trusted), in batches, from the array's recent audio.
"""

import wave
from collections import deque
from pathlib import Path
from typing import Callable, Optional

import numpy as np
from scipy.signal import resample_poly

from speech_event.core.array_spectra import hann, stft


class NoiseRecordingError(ValueError):
    """A noise recording that cannot seed the matrix (missing, wrong channels or format)."""


class NoiseCovariance:
    """Exponentially forgotten average of the STFT frames' outer products, [bins, mics, mics].

    Each frame adds with weight 1 and every earlier one decays by exp(-hop / time constant),
    so the matrix follows a change of the noise within about `time_constant_s` of noise.
    """

    def __init__(self, n_microphones: int, nfft: int, sample_rate: int,
                 time_constant_s: float):
        self.n_microphones = n_microphones
        self.nfft = nfft
        self.sample_rate = sample_rate
        self._window = hann(nfft, np.float64)
        self._decay = float(np.exp(-(nfft // 2) / (time_constant_s * sample_rate)))
        # (sum, weight), replaced whole: read from another thread than the one observing
        self._state = (np.zeros((nfft // 2 + 1, n_microphones, n_microphones), complex), 0.0)
        self.noise_s = 0.0          # seconds of noise observed (not forgotten)

    def observe(self, signals: np.ndarray) -> None:
        """Noise-only audio [microphones, n] (n of at least nfft samples, else ignored)."""
        spectra = stft(signals, self._window)                         # [mics, frames, bins]
        n_frames = spectra.shape[1]
        if n_frames < 1:
            return
        hop = self.nfft // 2
        # the newest frame weighs 1, the one before decay, ...
        weights = self._decay ** np.arange(n_frames - 1, -1, -1)
        batch = np.einsum('t,itf,jtf->fij', weights, spectra, spectra.conj())
        total, weight = self._state
        forgotten = self._decay ** n_frames
        self._state = (total * forgotten + batch, weight * forgotten + weights.sum())
        self.noise_s += (n_frames * hop) / self.sample_rate

    def matrix(self) -> Optional[np.ndarray]:
        """The average [bins, mics, mics], per frame; None before any noise was observed."""
        total, weight = self._state
        return total / weight if weight > 0 else None

    def seed_from_wav(self, path: Path) -> None:
        """Observe a recording of the robot's noise: a WAV with one channel per microphone,
        in the order of the geometry file (audio_recorder's `<output_prefix>.wav`)."""
        self.observe(read_noise_recording(path, self.n_microphones, self.sample_rate))


def read_noise_recording(path: Path, n_microphones: int, sample_rate: int) -> np.ndarray:
    """A 16-bit PCM WAV with `n_microphones` channels as float [microphones, n] at
    `sample_rate` (resampled from the file's rate)."""
    path = Path(path)
    if not path.is_file():
        raise NoiseRecordingError(f'{path} does not exist')
    try:
        with wave.open(str(path), 'rb') as wav:
            channels, width, rate = wav.getnchannels(), wav.getsampwidth(), wav.getframerate()
            frames = wav.readframes(wav.getnframes())
    except (wave.Error, EOFError) as error:
        raise NoiseRecordingError(f'{path} is not a readable WAV file: {error}') from None
    if channels != n_microphones or width != 2:
        raise NoiseRecordingError(
            f'{path} has {channels} channel(s) of {8 * width}-bit samples; it needs '
            f'{n_microphones} channels of 16-bit PCM, one per microphone in the geometry '
            "file's order (audio_recorder's multichannel WAV)")
    signals = np.frombuffer(frames, '<i2').reshape(-1, channels).T / 32768.0
    if signals.shape[1] < rate:
        raise NoiseRecordingError(f'{path} holds {signals.shape[1] / rate:.2f} s; record at '
                                  'least a second (30 s is better) of the robot alone')
    if rate != sample_rate:
        divisor = np.gcd(rate, sample_rate)
        signals = resample_poly(signals, sample_rate // divisor, rate // divisor, axis=1)
    return signals


class NoiseLearner:
    """Feeds a NoiseCovariance with the chunks that are noise, from the array's audio.

    `chunk(start, end, is_noise)` is told of every VAD chunk in stream order; `span(start,
    end)` gives the array's audio [microphones, n] at those stream positions (None when not
    held). A run of noise chunks is committed in pieces of `batch_samples` once
    `settle_samples` of noise have followed them; a chunk that is not noise drops the
    unsettled ones before it.
    """

    def __init__(self, covariance: NoiseCovariance, span: Callable, settle_samples: int,
                 batch_samples: int):
        self.covariance = covariance
        self._span = span
        self._settle = settle_samples
        self._batch = max(batch_samples, covariance.nfft)
        self._unsettled = deque()       # (start, end) of noise chunks not yet trusted
        self._settled_start = None      # the start of the settled run not yet committed
        self._settled_end = None

    def reset(self) -> None:
        """A new stream: positions start again; what is pending is dropped (the matrix
        stays: the robot is the same)."""
        self._unsettled.clear()
        self._settled_start = self._settled_end = None

    def chunk(self, start: int, end: int, is_noise: bool) -> None:
        if not is_noise:
            self._commit()
            self._unsettled.clear()
            self._settled_start = None
            return
        if self._unsettled and self._unsettled[-1][1] != start:
            self.reset()                # not contiguous: a restart not told of
        self._unsettled.append((start, end))
        while self._unsettled and end - self._unsettled[0][1] >= self._settle:
            chunk_start, chunk_end = self._unsettled.popleft()
            if self._settled_start is None:
                self._settled_start = chunk_start
            self._settled_end = chunk_end
        if self._settled_start is not None and \
                self._settled_end - self._settled_start >= self._batch:
            self._commit()

    def _commit(self) -> None:
        if self._settled_start is None:
            return
        start, end = self._settled_start, self._settled_end
        hop = self.covariance.nfft // 2
        n_frames = (end - start - self.covariance.nfft) // hop + 1
        if n_frames < 1:
            return
        signals = self._span(start, end)
        if signals is not None:
            self.covariance.observe(signals)
        # the next batch begins where the next frame would have
        self._settled_start = start + n_frames * hop


# The least diagonal loading, full scale 1.0: digital silence (a muted microphone, zeros
# before the driver starts) has no noise at all, and its matrix no inverse.
MIN_LOADING = 1e-12


def regularised_inverse(noise: np.ndarray, loading: float) -> np.ndarray:
    """N^-1 per frequency, [bins, mics, mics], with `loading` times the mean microphone's
    noise power added to the diagonal (a matrix from few frames is near singular), at least
    MIN_LOADING (where there was no noise the beam becomes delay-and-sum)."""
    n_mics = noise.shape[-1]
    power = np.real(np.trace(noise, axis1=1, axis2=2)) / n_mics
    diagonal = np.maximum(loading * power, MIN_LOADING)
    return np.linalg.inv(noise + diagonal[:, None, None] * np.eye(n_mics))


def whitened_response(steering: np.ndarray, inverse: np.ndarray,
                      covariance: np.ndarray) -> np.ndarray:
    """How much more than the noise the array hears from each direction: per frequency the
    output power of an MVDR beam at it over that beam's noise power, d^H N^-1 X N^-1 d /
    d^H N^-1 d, normalised by its best direction (so every frequency counts alike, as the
    phase transform makes them), summed over frequencies. `steering` [directions, bins,
    mics], `inverse` N^-1 and `covariance` X [bins, mics, mics]. The noise alone (X = N)
    gives the same from every direction; the robot's fan, whitened away, no peak."""
    whitened = np.einsum('fij,fjk,fkl->fil', inverse, covariance, inverse)
    signal = np.real(np.einsum('afi,fij,afj->af', steering.conj(), whitened, steering))
    noise = np.real(np.einsum('afi,fij,afj->af', steering.conj(), inverse, steering))
    response = signal / np.maximum(noise, 1e-30)
    return (response / np.maximum(response.max(axis=0, keepdims=True), 1e-30)).sum(axis=1)
