"""Speech segments to text with faster-whisper, on a worker thread.

Transcription runs on one worker thread, never on the thread that receives audio, so audio
keeps flowing while Whisper works. It starts early: when the segmenter announces the segment
a pause would give (`SpeechPaused`), that audio is transcribed while the node waits to be
sure the speaker has finished; when the segment then ends with the same audio, the early
result is used, so the wait for the end of the utterance and the transcription overlap. If
the speaker goes on, the early result is thrown away.
"""

import os
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from speech_event.silero_vad import SAMPLE_RATE
from speech_event.speech_segmenter import Segment, SegmentEnded, SpeechPaused, SpeechResumed


@dataclass(frozen=True)
class Transcription:
    text: str
    audio_s: float       # duration of the audio transcribed
    compute_s: float     # denoising and Whisper


class UnsupportedLanguage(ValueError):
    """The `language` asked for is not one the model knows."""


class WhisperTranscriber:
    """A faster-whisper model: a local CTranslate2 directory or a Hugging Face model id."""

    def __init__(self, model: str, device: str, compute_type: str, language: str,
                 local_files_only: bool):
        from faster_whisper import WhisperModel   # heavy import, only where it is used
        self._model = WhisperModel(model, device=device, compute_type=compute_type,
                                   cpu_threads=os.cpu_count() or 0,
                                   local_files_only=local_files_only)
        supported = self._model.supported_languages
        if language not in supported:
            raise UnsupportedLanguage(
                f"the model is English-only; language '{language}' needs a multilingual model"
                if supported == ['en'] else
                f"'{language}' is not a Whisper language code (e.g. 'en', 'fr', 'sw', 'rw')")
        self.language = language

    def __call__(self, audio: np.ndarray) -> str:
        segments, _info = self._model.transcribe(
            np.asarray(audio, np.float32), language=self.language,
            # a segment is one utterance: no timestamps, nothing carried between segments,
            # and no second VAD (ours has already cut the audio)
            without_timestamps=True, condition_on_previous_text=False, vad_filter=False)
        return ' '.join(segment.text.strip() for segment in segments).strip()

    def warm_up(self) -> None:
        """One transcription of a second of low noise, so the first real one is not slow."""
        noise = np.random.default_rng(0).standard_normal(SAMPLE_RATE).astype(np.float32)
        self(1e-3 * noise)


class SegmentTranscriber:

    def __init__(self, transcribe: Callable[[np.ndarray], str],
                 prepare: Optional[Callable[[np.ndarray], np.ndarray]] = None):
        """`transcribe` turns 16 kHz audio into text; `prepare` (the denoiser) runs first."""
        self._transcribe = transcribe
        self._prepare = prepare
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix='transcriber')
        self._early: Optional[tuple] = None          # (segment key, future)
        self.early_results_used = 0

    def handle(self, event) -> Optional[Future]:
        """Follow one segmenter event; for a segment that ended, the future of its text."""
        if isinstance(event, SpeechPaused):
            self._withdraw_early()
            self._early = (event.segment.key, self._submit(event.segment))
        elif isinstance(event, SpeechResumed):
            self._withdraw_early()
        elif isinstance(event, SegmentEnded):
            early, self._early = self._early, None
            if early is not None and early[0] == event.segment.key:
                self.early_results_used += 1
                return early[1]
            if early is not None:
                early[1].cancel()
            return self._submit(event.segment)
        return None

    def shutdown(self) -> None:
        self._worker.shutdown(wait=True, cancel_futures=True)

    def _withdraw_early(self) -> None:
        if self._early is not None:
            self._early[1].cancel()    # a job already running finishes and is ignored
            self._early = None

    def _submit(self, segment: Segment) -> Future:
        return self._worker.submit(self._run, segment.audio)

    def _run(self, audio: np.ndarray) -> Transcription:
        started = time.perf_counter()
        cleaned = self._prepare(audio) if self._prepare is not None else audio
        text = self._transcribe(cleaned)
        return Transcription(text, len(audio) / SAMPLE_RATE, time.perf_counter() - started)
