"""SpeechDenoiser: takes the robot's own noise out of a speech segment before Whisper.

Three stages, all zero-phase (the segment is complete, so nothing needs to be causal):
1. a band-pass keeping the speech band, which drops the fan's rumble below it;
2. notch filters at the tonal peaks of the noise profile (Pepper's fan harmonics);
3. Wiener spectral subtraction, with a noise power spectrum that blends a rolling estimate
   (from the audio the VAD calls non-speech) with the static profile: `noise_alpha` is the
   weight of the rolling one. The noise spectrum is corrected for what stages 1 and 2 have
   already removed, so the subtraction does not remove it twice.
"""

import threading
from typing import Optional

import numpy as np
from scipy.signal import butter, iirnotch, istft, sosfiltfilt, sosfreqz, stft, tf2sos

from speech_event.core.noise_profile import NoiseProfile

BAND_HZ = (80.0, 7500.0)
NOTCH_Q = 30.0                 # bandwidth f / Q: 6 Hz at Pepper's 182 Hz fundamental
NOTCH_MIN_PROMINENCE_DB = 8.0  # how far a tone must stand out of the noise floor
MAX_NOTCHES = 8
FRAME = 512                    # Wiener STFT frame at 16 kHz (32 ms), hop a quarter of it
HOP = FRAME // 4
DECISION_DIRECTED_WEIGHT = 0.98
GAIN_FLOOR = 0.1               # -20 dB at most: deeper gains leave "musical noise"
ROLLING_TIME_CONSTANT_S = 2.0


class SpeechDenoiser:

    def __init__(self, profile: NoiseProfile, noise_alpha: float):
        self.sample_rate = profile.sample_rate
        self.noise_alpha = noise_alpha
        self._window = np.hanning(FRAME + 1)[:FRAME]    # periodic Hann, as scipy's stft uses
        self._bandpass = butter(4, BAND_HZ, btype='bandpass', fs=self.sample_rate,
                                output='sos')
        self.notch_hz = profile.tonal_peaks(NOTCH_MIN_PROMINENCE_DB, *BAND_HZ, MAX_NOTCHES)
        self._notches = [tf2sos(*iirnotch(f, NOTCH_Q, fs=self.sample_rate))
                         for f in self.notch_hz]
        self._bin_hz = np.fft.rfftfreq(FRAME, 1.0 / self.sample_rate)
        # |H|^2 of the filters, applied forwards and backwards: the power they let through.
        self._filter_power = self._power_response(self._bandpass) ** 2
        for notch in self._notches:
            self._filter_power *= self._power_response(notch) ** 2
        self._static_noise = self._frame_power(
            profile.band_mean_psd(self._bin_hz, self._bin_hz[1]))
        self._rolling_noise: Optional[np.ndarray] = None
        self._rolling_weight = (FRAME / self.sample_rate) / ROLLING_TIME_CONSTANT_S
        self._lock = threading.Lock()     # noise arrives on the audio thread, speech on another

    def observe_noise(self, frame: np.ndarray) -> None:
        """Fold a non-speech frame of FRAME raw samples into the rolling noise estimate."""
        power = np.abs(np.fft.rfft(self._window * frame) / self._window.sum()) ** 2
        with self._lock:
            if self._rolling_noise is None:
                self._rolling_noise = power
            else:
                self._rolling_noise += self._rolling_weight * (power - self._rolling_noise)

    def noise_power(self) -> np.ndarray:
        """The noise power per STFT bin before filtering, as the subtraction uses it."""
        with self._lock:
            rolling = None if self._rolling_noise is None else self._rolling_noise.copy()
        if rolling is None:
            return self._static_noise
        return self.noise_alpha * rolling + (1.0 - self.noise_alpha) * self._static_noise

    def __call__(self, audio: np.ndarray) -> np.ndarray:
        """The segment (float, at the profile's rate) with the noise taken out."""
        audio = np.asarray(audio, np.float64)
        if len(audio) < 2 * FRAME:    # too short to filter or analyse; Whisper gets it as is
            return audio.astype(np.float32)
        filtered = sosfiltfilt(self._bandpass, audio)
        for notch in self._notches:
            filtered = sosfiltfilt(notch, filtered)
        _, _, spectrum = stft(filtered, self.sample_rate, window='hann', nperseg=FRAME,
                              noverlap=FRAME - HOP)
        noise = np.maximum(self.noise_power() * self._filter_power, 1e-20)
        gain = self._wiener_gain(np.abs(spectrum) ** 2 / noise[:, np.newaxis])
        _, cleaned = istft(spectrum * gain, self.sample_rate, window='hann', nperseg=FRAME,
                           noverlap=FRAME - HOP)
        return cleaned[:len(audio)].astype(np.float32)

    @staticmethod
    def _wiener_gain(posterior_snr: np.ndarray) -> np.ndarray:
        """Wiener gains per bin and frame, the prior SNR estimated decision-directed
        (Ephraim and Malah): smoothing it over frames keeps noise-only bins from flickering
        open, which is what leaves 'musical noise'."""
        gain = np.empty_like(posterior_snr)
        previous_clean = np.zeros(posterior_snr.shape[0])   # |clean|^2 / noise, last frame
        for t in range(posterior_snr.shape[1]):
            prior = DECISION_DIRECTED_WEIGHT * previous_clean + \
                (1 - DECISION_DIRECTED_WEIGHT) * np.maximum(posterior_snr[:, t] - 1.0, 0.0)
            gain[:, t] = np.maximum(prior / (1.0 + prior), GAIN_FLOOR)
            previous_clean = gain[:, t] ** 2 * posterior_snr[:, t]
        return gain

    def _frame_power(self, one_sided_psd: np.ndarray) -> np.ndarray:
        """Expected |X|^2 of a noise of that PSD in one stft() bin (scaling 'spectrum')."""
        return one_sided_psd / 2 * self.sample_rate * np.sum(self._window ** 2) \
            / self._window.sum() ** 2

    def _power_response(self, sos: np.ndarray) -> np.ndarray:
        _, response = sosfreqz(sos, worN=self._bin_hz, fs=self.sample_rate)
        return np.abs(response) ** 2
