"""Microphone samples in, VAD probabilities and utterance events out.

The stream is resampled to 16 kHz, cut into the VAD's 512-sample chunks, and each chunk is
either let by the RMS gate (too quiet to be speech: probability 0, the model is not run)
or scored by Silero VAD; the segmenter turns the probabilities into segments, and the
utterance joiner joins segments separated by short pauses. Every chunk goes to `on_chunk`
with its stream position and whether it is clearly not speech (the noise the denoiser and
the array's noise learner learn from).
"""

import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional

import numpy as np

from speech_event.core.audio_input import rms
from speech_event.core.silero_vad import CHUNK_SAMPLES, SAMPLE_RATE, SileroVad
from speech_event.core.speech_segmenter import Segment, SegmenterConfig, SpeechSegmenter
from speech_event.core.utterance_joiner import UtteranceJoiner
from speech_event.core.vad_chunks import VadChunks


@dataclass
class FrontEndOutput:
    probabilities: List[float] = field(default_factory=list)
    events: list = field(default_factory=list)


@dataclass
class VadCost:
    chunks: int = 0          # chunks scored by the model
    gated: int = 0           # chunks the RMS gate let by
    seconds: float = 0.0     # time spent in the model


class SpeechFrontEnd:

    def __init__(self, input_rate: int, vad: SileroVad, segmenter_config: SegmenterConfig,
                 intensity_threshold: float, utterance_pause_ms: int,
                 is_complete: Optional[Callable[[Segment], bool]] = None,
                 on_chunk: Optional[Callable[[int, int, np.ndarray, bool], None]] = None):
        if segmenter_config.sample_rate != SAMPLE_RATE:
            raise ValueError(f'the VAD runs at {SAMPLE_RATE} Hz, not '
                             f'{segmenter_config.sample_rate} Hz')
        self._chunks = VadChunks(input_rate)
        self._vad = vad
        vad.reset()
        self.segmenter = SpeechSegmenter(segmenter_config)
        self.joiner = UtteranceJoiner(SAMPLE_RATE, utterance_pause_ms,
                                      segmenter_config.max_speech_s, is_complete)
        self.intensity_threshold = intensity_threshold
        self._on_chunk = on_chunk
        self._position = 0            # stream position of the next chunk
        self.cost = VadCost()

    def reset(self) -> None:
        """A new stream: after a gap in the audio, or when processing resumes."""
        self._chunks.reset()
        self._vad.reset()
        self.segmenter.reset()
        self.joiner.reset()
        self._position = 0

    def push(self, samples: np.ndarray) -> FrontEndOutput:
        """Take the next mono block at the input rate (float, full scale 1.0)."""
        output = FrontEndOutput()
        for chunk in self._chunks.push(samples):
            probability = self._score(chunk)
            output.probabilities.append(probability)
            output.events += self.joiner.push(chunk, self.segmenter.push(chunk, probability))
            is_noise = self.segmenter.open_segment is None and \
                probability < self.segmenter.config.neg_threshold
            if self._on_chunk is not None:
                self._on_chunk(self._position, self._position + CHUNK_SAMPLES, chunk, is_noise)
            self._position += CHUNK_SAMPLES
        return output

    def finish(self) -> list:
        """End the utterance in progress now; its events."""
        return self.joiner.finish(self.segmenter.finish())

    def _score(self, chunk: np.ndarray) -> float:
        if rms(chunk) < self.intensity_threshold:
            self._vad.skip(chunk)
            self.cost.gated += 1
            return 0.0
        started = time.perf_counter()
        probability = self._vad.probability(chunk)
        self.cost.seconds += time.perf_counter() - started
        self.cost.chunks += 1
        return probability
