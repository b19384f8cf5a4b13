"""Speech segments to text with faster-whisper, on a worker thread.

Transcription runs on one worker thread, never on the thread that receives audio, so audio
keeps flowing while Whisper works. It starts early: when the segmenter announces the segment
a pause would give (`SpeechPaused`), that audio is transcribed while the node waits to be
sure the speaker has finished; when the segment then ends with the same audio, the early
result is used, so the wait for the end of the utterance and the transcription overlap. If
the speaker goes on, the early result is thrown away.

With a context window, an utterance that begins soon after the previous one ended is
transcribed together with it: the previous audio first, its text forced as Whisper's prefix,
and only what follows the prefix kept. The speaker's voice and the words before help the
small models most (tiny.en on the benchmark set, in the node: 21.6 % -> 12.2 % WER), at the
price of decoding the prefix again (0.44 -> 0.56 s per utterance on 2 cores).
"""

import os
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from speech_event.core.silero_vad import SAMPLE_RATE
from speech_event.core.speech_segmenter import Segment, SegmentEnded, SpeechPaused, SpeechResumed
from speech_event.core.srp_phat import wrap_degrees
from speech_event.core.vocabulary import copied


# Whisper hears at most 30 s at once; the context is left out where both would not fit.
MAX_AUDIO_S = 29.0


@dataclass(frozen=True)
class Context:
    """An utterance as context for the next: its audio as transcribed and its text."""
    audio: np.ndarray
    text: str
    end_sample: int      # stream position just after it (Segment.end_sample)
    azimuth_deg: Optional[float] = None   # where its talker was, when known


@dataclass(frozen=True)
class Transcription:
    text: str
    audio_s: float       # duration of the audio transcribed
    compute_s: float     # denoising and Whisper
    as_context: Context  # this utterance as the next one's context


def ends_sentence(text: str) -> bool:
    """Whether Whisper's transcript ends a sentence (its punctuation: . ? !, not an
    ellipsis): the speaker has probably finished the turn."""
    text = text.rstrip()
    return text.endswith(('.', '?', '!')) and not text.endswith('..')


class UnsupportedLanguage(ValueError):
    """The `language` asked for is not one the model knows."""


# Whisper's encoder takes at most 30 s (3000 feature frames of 10 ms). Given the utterance
# and silence up to `window_s` instead, it costs a third (tiny.en on 2 cores: 0.12 s for 20 s
# against 0.38 s for 30 s, attention being quadratic), and the text is as good; below about
# 10 s the decoder starts repeating itself (the model was trained on 30 s windows).
FRAMES_PER_S = 100
MAX_FRAMES = 3000
# faster-whisper's rule for an empty window: likely no speech and an unlikely text
NO_SPEECH_PROBABILITY = 0.6
LOG_PROBABILITY_THRESHOLD = -1.0


class WhisperTranscriber:
    """A faster-whisper model: a local CTranslate2 directory or a Hugging Face model id.

    Decodes as faster-whisper's `transcribe` does with one temperature (0), no timestamps
    and nothing carried over (the same prompt, beam search, token suppression and
    no-speech rule), but gives the encoder a window of `window_s` (30: Whisper's own)."""

    def __init__(self, model: str, device: str, compute_type: str, language: str,
                 local_files_only: bool, prompt_text: str = '',
                 vocabulary: Sequence[str] = (), window_s: float = 20.0):
        """`prompt_text`: the previous text of Whisper's prompt (the vocabulary's hint, as
        `vocabulary.prompt_text` writes it); `vocabulary`: its entries, for telling a
        transcript that copies the prompt (decoded again without it); empty: neither."""
        from faster_whisper import WhisperModel   # heavy import, only where it is used
        from faster_whisper.tokenizer import Tokenizer
        from faster_whisper.transcribe import get_suppressed_tokens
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
        self._window_frames = min(MAX_FRAMES, round(window_s * FRAMES_PER_S))
        self._tokenizer = Tokenizer(self._model.hf_tokenizer, self._model.model.is_multilingual,
                                    task='transcribe', language=language)
        self._suppressed = get_suppressed_tokens(self._tokenizer, [-1])
        # the previous text of the prompt, as faster-whisper gives its hotwords, but with a
        # forced prefix too (faster-whisper drops them there, so an utterance transcribed
        # with context lost them)
        self.max_prompt_tokens = self._model.max_length // 2 - 1
        tokens = self._tokenizer.encode(' ' + prompt_text.strip()) if prompt_text.strip() \
            else []
        self.prompt_overflow = max(len(tokens) - self.max_prompt_tokens, 0)
        self._prompt_tokens = tokens[:self.max_prompt_tokens]
        self._vocabulary = tuple(vocabulary)
        self.copies_decoded_again = 0

    def __call__(self, audio: np.ndarray, context: Optional[Context] = None) -> str:
        prefix = None
        if context is not None:
            audio, prefix = np.concatenate([context.audio, audio]), context.text
        import ctranslate2
        features = self._model.feature_extractor(np.asarray(audio, np.float32))
        # zero frames after the audio, as faster-whisper pads, to the window (an even
        # length: the encoder's convolution halves it)
        frames = min(MAX_FRAMES, max(self._window_frames, features.shape[-1]))
        frames += frames % 2
        features = np.pad(features[:, :frames], ((0, 0), (0, frames - features.shape[-1])))
        encoded = self._model.model.encode(
            ctranslate2.StorageView.from_array(np.ascontiguousarray(features[None], np.float32)),
            to_cpu=False)
        text = self._decode(encoded, self.prompt(prefix), prefix)
        if self._vocabulary and copied(text, self._vocabulary):
            self.copies_decoded_again += 1
            text = self._decode(encoded, self.prompt(prefix, with_text=False), prefix)
        return text

    def _decode(self, encoded, prompt: List[int], prefix: Optional[str]) -> str:
        # beam search only, never the fallback to sampling: the same audio, the same text
        result = self._model.model.generate(
            encoded, [prompt], beam_size=5, patience=1, length_penalty=1,
            max_length=self._model.max_length, return_scores=True,
            return_no_speech_prob=True, suppress_blank=True,
            suppress_tokens=self._suppressed)[0]
        tokens = result.sequences_ids[0]
        average_log_probability = result.scores[0] * len(tokens) / (len(tokens) + 1)
        if result.no_speech_prob > NO_SPEECH_PROBABILITY and \
                average_log_probability < LOG_PROBABILITY_THRESHOLD:
            return ''
        text = self._tokenizer.decode(tokens).strip()
        return _after_prefix(text, prefix) if prefix else text

    def prompt(self, prefix: Optional[str] = None, with_text: bool = True) -> List[int]:
        """Whisper's prompt tokens: the previous text (unless `with_text` is false), the
        start of the transcript, and the forced prefix where one is given."""
        return self._model.get_prompt(self._tokenizer,
                                      self._prompt_tokens if with_text else [],
                                      without_timestamps=True, prefix=prefix)

    def warm_up(self) -> None:
        """One transcription of a second of low noise, so the first real one is not slow."""
        noise = np.random.default_rng(0).standard_normal(SAMPLE_RATE).astype(np.float32)
        self(1e-3 * noise)


def _after_prefix(text: str, prefix: str) -> str:
    """The text Whisper wrote after the forced prefix (decoding concatenates tokens, so the
    output begins with the prefix exactly), without the punctuation that ends the prefix's
    sentence when the prefix lacked it ("... the Kigali room" + ". Ask Amara ...")."""
    prefix = prefix.strip()
    if not text.startswith(prefix):
        return text
    return text[len(prefix):].lstrip(' .,;:!?')


class SegmentTranscriber:

    def __init__(self, transcribe: Callable[..., str],
                 prepare: Optional[Callable[[Segment], Tuple[np.ndarray, Optional[float]]]]
                 = None, context_window_s: float = 0.0, context_max_turn_deg: float = 180.0):
        """`transcribe(audio[, context])` turns 16 kHz audio into text; `prepare(segment)`
        first makes the audio Whisper hears (the beamformer, the denoiser) and says where
        its talker is (degrees, None: not known). An utterance beginning at most
        `context_window_s` after the previous transcribed one ended gets that one as
        context (0: never), unless both directions are known and differ by more than
        `context_max_turn_deg`: another talker, whose voice and words would mislead."""
        self._transcribe = transcribe
        self._prepare = prepare
        self._context_window = round(context_window_s * SAMPLE_RATE)
        self._max_turn_deg = context_max_turn_deg
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix='transcriber')
        self._early: Optional[tuple] = None          # (segment key, future)
        self._lock = threading.Lock()
        self._context: Optional[Context] = None      # the last final transcription
        self._stream = 0                             # counts the stream restarts
        self.early_results_used = 0

    def handle(self, event) -> Optional[Future]:
        """Follow one segmenter event; for a segment announced or ended, the future of its
        text."""
        if isinstance(event, SpeechPaused):
            self._withdraw_early()
            self._early = (event.segment.key, self._submit(event.segment))
            return self._early[1]
        elif isinstance(event, SpeechResumed):
            self._withdraw_early()
        elif isinstance(event, SegmentEnded):
            early, self._early = self._early, None
            if early is not None and early[0] == event.segment.key:
                self.early_results_used += 1
                final = early[1]
            else:
                if early is not None:
                    early[1].cancel()
                final = self._submit(event.segment)
            with self._lock:
                stream = self._stream
            final.add_done_callback(lambda done: self._remember(done, stream))
            return final
        return None

    def early_text(self, key, timeout_s: float) -> Optional[str]:
        """The early transcript of the segment announced with `key`, waited for up to
        `timeout_s` (then TimeoutError); None when there is none or it failed."""
        if self._early is None or self._early[0] != key:
            return None
        future = self._early[1]
        done = wait([future], timeout=timeout_s).done
        if not done:
            raise TimeoutError(f'no early transcript within {timeout_s} s')
        if future.cancelled() or future.exception() is not None:
            return None       # a failure is logged where the result is used
        return future.result().text

    def forget_context(self) -> None:
        """The stream restarted (a gap, a pause): what came before is no one's context."""
        with self._lock:
            self._context = None
            self._stream += 1     # a result still coming belongs to the old stream

    def shutdown(self) -> None:
        self._worker.shutdown(wait=True, cancel_futures=True)

    def _withdraw_early(self) -> None:
        if self._early is not None:
            self._early[1].cancel()    # a job already running finishes and is ignored
            self._early = None

    def _remember(self, future: Future, stream: int) -> None:
        if future.cancelled() or future.exception() is not None:
            return
        context = future.result().as_context
        with self._lock:
            if context.text and stream == self._stream:
                self._context = context

    def _context_for(self, segment: Segment, azimuth_deg: Optional[float]) -> Optional[Context]:
        with self._lock:
            context = self._context
        # a window of 0 disables the context, also for a segment that follows with no gap
        # (the speech after a max_speech_duration_s cut)
        if context is None or self._context_window <= 0:
            return None
        if azimuth_deg is not None and context.azimuth_deg is not None and \
                abs(wrap_degrees(azimuth_deg - context.azimuth_deg)) > self._max_turn_deg:
            return None
        gap = segment.end_sample - len(segment.audio) - context.end_sample
        fits = len(context.audio) + len(segment.audio) <= MAX_AUDIO_S * SAMPLE_RATE
        # positions restart with the stream, which forget_context() is told of; a negative
        # gap is a restart it was not told of
        return context if 0 <= gap <= self._context_window and fits else None

    def _submit(self, segment: Segment) -> Future:
        return self._worker.submit(self._run, segment)

    def _run(self, segment: Segment) -> Transcription:
        started = time.perf_counter()
        cleaned, azimuth_deg = self._prepare(segment) if self._prepare is not None \
            else (segment.audio, None)
        # chosen here, on the worker: the job before has finished and been remembered
        context = self._context_for(segment, azimuth_deg)
        text = self._transcribe(cleaned) if context is None else \
            self._transcribe(cleaned, context)
        return Transcription(text, len(segment.audio) / SAMPLE_RATE, time.perf_counter() - started,
                             Context(cleaned, text, segment.end_sample, azimuth_deg))
