"""Speech segments from per-chunk VAD probabilities: the two-threshold state machine.

A segment opens on the first chunk whose probability reaches `speech_threshold`; the
`pre_speech_ms` of audio before it are prepended, so the onset is not clipped. With
`onset_lookback_ms`, that buffer is taken before the earliest chunk of the last
`onset_lookback_ms` that already reached `neg_threshold`: after a while of steady fan noise
Silero scores a turn's first, soft words between the two thresholds and fires only on
later ones, up to a second after the real onset. Silence
starts at the first chunk below `neg_threshold` and is cancelled by a chunk reaching
`speech_threshold` again; chunks between the two thresholds change nothing (the
hysteresis, as in Silero's own VADIterator). After `min_silence_ms` of silence the segment
ends: its audio runs from the pre-speech buffer to the start of the silence plus a short
trailing pad. Segments with less than `min_speech_s` of speech are discarded; a segment
reaching `max_speech_s` is cut there and the speech that follows starts a new one.

Once the silence has lasted the trailing pad, the segment it would become (if long enough
to be kept) is announced (`SpeechPaused`), so that transcription can start while the node
waits to be sure the speaker has finished; `SpeechResumed` withdraws it.
"""

from collections import deque
from dataclasses import dataclass
from typing import List, Optional

import numpy as np

# Silence kept after the last speech (one VAD chunk): Whisper does better with a little, and
# the early transcription starts once it has been heard. On the benchmark set 32 ms and 64 ms
# gave the same WER (15.8 / 16.2 %), none 23 %, 200 ms 25 %.
TRAILING_PAD_MS = 32


# How long before its first likely-speech chunk speech may already have begun (Silero
# scores a soft onset low for a while in fan noise): kept out of a segment's noise sample.
VAD_ONSET_LAG_MS = 250


@dataclass(frozen=True)
class SegmenterConfig:
    sample_rate: int
    speech_threshold: float
    neg_threshold: float
    min_silence_ms: int
    min_speech_s: float
    max_speech_s: float
    pre_speech_ms: int
    onset_lookback_ms: int = 0


@dataclass(frozen=True)
class Segment:
    number: int            # 1, 2, ... in the order the segments opened
    audio: np.ndarray      # float32, from the pre-speech buffer to the trailing pad
    speech_s: float        # from the onset to the start of the silence (or the cut)
    end_sample: int        # stream position just after the audio
    speech_end_sample: int  # stream position where the silence began (or the cut)
    # leading samples that are noise only, the beamformer's sample of the noise: the
    # pre-speech buffer as far as it was heard, less VAD_ONSET_LAG_MS before the first
    # chunk that sounded like speech
    noise_samples: int = 0

    @property
    def key(self):
        """Equal for the announced and the final form of a segment with the same audio."""
        return self.number, self.end_sample


@dataclass(frozen=True)
class SpeechStarted:
    number: int


@dataclass(frozen=True)
class SpeechPaused:
    segment: Segment       # what the segment will be if the silence goes on


@dataclass(frozen=True)
class SpeechResumed:
    number: int


@dataclass(frozen=True)
class SegmentEnded:
    segment: Segment
    cause: str             # 'silence', 'max_duration' or 'forced'


@dataclass(frozen=True)
class SegmentDiscarded:
    number: int
    speech_s: float
    segment: Segment       # what it was: the utterance joiner may still make it one's start


class _RecentAudio:
    """The last `capacity` samples pushed."""

    def __init__(self, capacity: int):
        self._capacity = capacity
        self._samples = np.zeros(0, np.float32)

    def push(self, samples: np.ndarray) -> None:
        if self._capacity:
            self._samples = np.concatenate([self._samples, samples])[-self._capacity:]

    def take(self) -> np.ndarray:
        samples, self._samples = self._samples, np.zeros(0, np.float32)
        return samples


class SpeechSegmenter:

    def __init__(self, config: SegmenterConfig):
        self.config = config
        rate = config.sample_rate
        self._min_silence = round(config.min_silence_ms * rate / 1000)
        self._trailing_pad = min(round(TRAILING_PAD_MS * rate / 1000), self._min_silence)
        self._max_speech = round(config.max_speech_s * rate)
        self._min_speech = round(config.min_speech_s * rate)
        self._pre_speech = round(config.pre_speech_ms * rate / 1000)
        self._lookback = round(config.onset_lookback_ms * rate / 1000)
        self._onset_lag = round(VAD_ONSET_LAG_MS * rate / 1000)
        self._segments_opened = 0
        self.reset()

    @property
    def open_segment(self) -> Optional[int]:
        """The number of the segment in progress, None between segments."""
        return self._segments_opened if self._chunks is not None else None

    def reset(self) -> None:
        """Forget the stream (a gap, a pause): the open segment is dropped."""
        self._position = 0                        # stream samples seen
        self._recent = _RecentAudio(self._pre_speech + self._lookback)
        self._likely_speech = deque()             # starts of recent chunks >= neg_threshold
        self._chunks: Optional[List[np.ndarray]] = None
        self._audio_start = 0                     # stream position of the segment's audio
        self._noise_samples = 0
        self._onset = 0
        self._silence_start: Optional[int] = None
        self._announced = False

    def push(self, chunk: np.ndarray, probability: float) -> list:
        """Take the next chunk and its speech probability; return the events it causes."""
        start, self._position = self._position, self._position + len(chunk)
        if self._chunks is None:
            if probability < self.config.speech_threshold:
                self._recent.push(chunk)
                self._note_likely_speech(start, probability)
                return []
            return [self._open(chunk, start)]
        self._chunks.append(chunk)
        events = []
        if probability >= self.config.speech_threshold and self._silence_start is not None:
            self._silence_start = None
            if self._announced:
                self._announced = False
                events.append(SpeechResumed(self._segments_opened))
        elif probability < self.config.neg_threshold and self._silence_start is None:
            self._silence_start = start
        if self._silence_start is not None:
            silence = self._position - self._silence_start
            if silence >= self._min_silence:
                return events + [self._close('silence')]
            if silence >= self._trailing_pad and not self._announced and \
                    self._silence_start - self._onset >= self._min_speech:
                self._announced = True
                events.append(SpeechPaused(self._segment()))
        elif self._position - self._onset >= self._max_speech:
            events.append(self._close('max_duration'))
        return events

    def finish(self) -> list:
        """End the open segment now (processing paused, audio interrupted): its events."""
        return [self._close('forced')] if self._chunks is not None else []

    def _note_likely_speech(self, start: int, probability: float) -> None:
        if self._lookback and probability >= self.config.neg_threshold:
            self._likely_speech.append(start)
        while self._likely_speech and self._likely_speech[0] < start - self._lookback:
            self._likely_speech.popleft()

    def _open(self, chunk: np.ndarray, start: int) -> SpeechStarted:
        self._segments_opened += 1
        earliest = self._likely_speech[0] if self._likely_speech else start
        self._likely_speech.clear()
        lead_in = self._recent.take()
        lead_in = lead_in[max(0, len(lead_in) - (start - earliest) - self._pre_speech):]
        self._chunks = [lead_in, chunk]
        self._audio_start = start - len(lead_in)
        self._noise_samples = max(0, earliest - self._audio_start - self._onset_lag)
        self._onset = start
        self._silence_start = None
        self._announced = False
        return SpeechStarted(self._segments_opened)

    def _segment(self) -> Segment:
        """The open segment as it stands; silence beyond the trailing pad is left out."""
        end = self._position if self._silence_start is None else \
            min(self._position, self._silence_start + self._trailing_pad)
        audio = np.concatenate(self._chunks)[:end - self._audio_start]
        speech_end = self._position if self._silence_start is None else self._silence_start
        return Segment(self._segments_opened, audio,
                       (speech_end - self._onset) / self.config.sample_rate, end, speech_end,
                       self._noise_samples)

    def _close(self, cause: str):
        segment = self._segment()
        # The audio after the segment is the lead-in of the next one.
        self._recent.push(np.concatenate(self._chunks)[segment.end_sample - self._audio_start:])
        self._chunks = None
        if segment.speech_s < self.config.min_speech_s:
            return SegmentDiscarded(segment.number, segment.speech_s, segment)
        return SegmentEnded(segment, cause)
