"""Direction of a talker against the robot's own noise, for speech_localization. Pure numpy,
no ROS.

Plain SRP-PHAT steers at the loudest coherent source, and on Pepper that is the fan inside
the head: always there, from a fixed place. Two things make the localizer ignore it, as HARK
does with GEVD-MUSIC against the robot's noise:

- `SpeechGate`: Silero VAD on one microphone. A window in which fewer than four 32 ms chunks
  sound like speech is not localised (the fan alone gives no estimate) and is the noise to learn.
- `WhitenedSrp`: the steered response against the learned noise (noise_covariance's
  whitened response, the one MVDR finds the speaker with): the fan, whitened away, has no
  peak, a talker has. Until half a second of noise has been learned, plain SRP-PHAT.

A talker on the fan's own bearing (behind the head, where it sits) is whitened away with
it: such a talker is put in front, at the mirror direction.
"""

from typing import Optional

import numpy as np

from speech_event.core.array_spectra import (far_field_leads, peak_confidence,
                                            spatial_covariance, steering_vectors)
from speech_event.core.noise_covariance import (NoiseCovariance, regularised_inverse,
                                                whitened_response)
from speech_event.core.silero_vad import SileroVad
from speech_event.core.srp_phat import AzimuthEstimate, SrpPhat, refined_azimuth
from speech_event.core.vad_chunks import VadChunks

# Half a second of noise (about 45 frames of 1024 at 48 kHz, one window) before the whitened
# response is used: enough for a 4 x 4 matrix with the loading.
MIN_NOISE_S = 0.5
# Diagonal loading of the noise matrix: a tenth of the mean microphone's noise power (on the
# real-speech scenario, RT60 0.3 s, 15 dB: MAE 2.4 / 4.4 / 3.2 degrees with the in-head,
# mixed and copied fan, against 2.5 / 4.6 / 3.4 at a hundredth and 5.3 / 3.8 / 2.0 at 1).
LOADING = 0.1


# Chunks (32 ms) that must reach the gate's threshold for a window to be speech, 128 ms: one
# alone is often a click or Silero's first chunk of a stream, and a window whose speech is
# only its edge is mostly the fan.
MIN_SPEECH_CHUNKS = 4


class SpeechGate:
    """Silero VAD over one microphone's stream: how many chunks of each block pushed reach
    `threshold` (chunks carried over between blocks, as the recognizer's front end cuts
    them)."""

    def __init__(self, vad: SileroVad, input_rate: int, threshold: float):
        self._vad = vad
        self.threshold = threshold
        self._chunks = VadChunks(input_rate)
        self.reset()

    def reset(self) -> None:
        """A new stream (after a gap)."""
        self._vad.reset()
        self._chunks.reset()

    def push(self, samples: np.ndarray) -> int:
        """The next block of the microphone at the input rate; how many of the chunks it
        completed sound like speech."""
        return sum(self._vad.probability(chunk) >= self.threshold
                   for chunk in self._chunks.push(samples))


class WhitenedSrp:
    """SRP-PHAT's grid and band, the response whitened by the learned noise."""

    def __init__(self, srp: SrpPhat, positions: np.ndarray, noise: NoiseCovariance):
        settings = srp.settings
        if (noise.nfft, noise.sample_rate) != (settings.nfft, settings.sample_rate):
            raise ValueError('the noise must be learned with the localizer\'s nfft and rate')
        self._srp = srp
        self.noise = noise
        self._bins = settings.frequency_bins()
        frequencies = self._bins * settings.sample_rate / settings.nfft
        self._steering = steering_vectors(frequencies, far_field_leads(
            positions, srp.azimuths_deg, settings.speed_of_sound))

    @property
    def ready(self) -> bool:
        return self.noise.noise_s >= MIN_NOISE_S

    def locate(self, signals: np.ndarray) -> Optional[AzimuthEstimate]:
        """The talker's azimuth and confidence (peak - mean) / mean; None until enough noise
        has been learned."""
        if not self.ready:
            return None
        spectra = self._srp.stft(signals)[..., self._bins]          # [mics, frames, bins]
        inverse = regularised_inverse(self.noise.matrix()[self._bins], LOADING)
        response = whitened_response(self._steering, inverse, spatial_covariance(spectra))
        peak, confidence = peak_confidence(response)
        return AzimuthEstimate(refined_azimuth(self._srp.azimuths_deg, response, peak),
                               confidence)
