"""Speech segments to utterances: segments separated by short pauses are one utterance.

The segmenter ends a segment after `min_silence_duration_ms` of silence, and people pause
that long inside a sentence ("And so, my fellow Americans: ask not ..."). Whisper hears
such a sentence much better whole than in pieces, so a segment that ends is held: if the
next segment starts within `pause_ms` of the end of its speech, the two are one utterance,
with the pause's audio between them as it was heard; once the silence reaches `pause_ms`,
the utterance ends. The early transcription still starts at each pause (the joined
utterance so far is announced, `SpeechPaused`), so with Whisper busy for about as long as
the pause anyway, the wait costs little latency.

A segment too short to keep (`SegmentDiscarded`) is held the same way: if speech follows
within `pause_ms`, it is the utterance's beginning (in fan noise Silero often scores the
first, softest words of a turn below the onset threshold but for a blip, then fires on the
words after); otherwise it is discarded once the pause is over. Inside an utterance's pause
such a segment is only part of the pause's audio.

A turn that already reads as finished need not wait out the pause. With `is_complete` (a
judge of the utterance so far, in practice: does its early transcript end a sentence?), the
utterance ends as soon as its segment has ended (`min_silence_ms`) once `completed(key)`
says so; and when speech resumes within the pause before that is known, `is_complete` is
asked (it may wait for the early transcript): a complete one ends there and the speech is
the next utterance. Which audio makes an utterance thus depends only on the transcripts,
never on how fast they came, so replays stay repeatable; only the time of the end does.

Events in and out are the segmenter's, numbered by utterance; an utterance of
`max_speech_s` or more takes no further segment; a segment cut at `max_speech_s` or by
`finish()` ends its utterance at once.
"""

from dataclasses import replace
from typing import Callable, Optional

import numpy as np

from speech_event.core.speech_segmenter import (Segment, SegmentDiscarded, SegmentEnded,
                                           SpeechPaused, SpeechResumed, SpeechStarted)


class UtteranceJoiner:

    def __init__(self, sample_rate: int, pause_ms: int, max_speech_s: float,
                 is_complete: Optional[Callable[[Segment], bool]] = None):
        self._is_complete = is_complete
        self._pause = round(pause_ms * sample_rate / 1000)
        self._max_audio = round(max_speech_s * sample_rate)
        # the pause's audio, from the end of one segment's audio to the next one's lead-in
        self._recent_capacity = self._pause + sample_rate
        self._utterances = 0
        self.reset()

    @property
    def open_utterance(self) -> Optional[int]:
        """The number of the utterance in progress (speaking or in a pause), else None."""
        return self._utterances if self._segment_open or self._held is not None else None

    def reset(self) -> None:
        """A new stream: what is held is dropped."""
        self._position = 0
        self._held: Optional[Segment] = None     # the utterance so far, its last segment ended
        self._held_too_short = False             # what is held is one segment too short to keep
        self._recent = np.zeros(0, np.float32)   # the stream's last samples, up to _position
        self._since_held = self._recent          # from the held one's end to a new onset
        self._segment_open = False
        self._completed_key = None               # the utterance known to read complete

    def push(self, chunk: np.ndarray, events: list) -> list:
        """The segmenter's events for `chunk`, the stream's next chunk, as utterance events."""
        self._position += len(chunk)
        self._recent = np.concatenate([self._recent, chunk])[-self._recent_capacity:]
        joined = []
        for event in events:
            joined += self._follow(event)
        if self._held is not None and not self._segment_open and \
                self._position - self._held.speech_end_sample >= self._pause:
            joined.append(self._end_held())
        return joined

    def completed(self, key) -> list:
        """The utterance announced with `key` reads complete: if it is held in its pause, it
        ends now; if its segment is still ending, it ends with the segment."""
        if self._is_complete is None:
            return []
        self._completed_key = key
        if self._held is not None and not self._segment_open and not self._held_too_short \
                and self._held.key == key:
            return [self._end_held()]
        return []

    def finish(self, events: list) -> list:
        """The segmenter's events from `finish()`: the utterance in progress ends now."""
        joined = []
        for event in events:
            joined += self._follow(event)
        if self._held is not None:
            joined.append(self._end_held())
        return joined

    def _follow(self, event) -> list:
        if isinstance(event, SpeechStarted):
            self._segment_open = True
            if self._held is not None and len(self._held.audio) < self._max_audio and \
                    (self._held_too_short or not self._reads_complete()):
                recent_start = self._position - len(self._recent)
                self._since_held = self._recent[self._held.end_sample - recent_start:]
                return [SpeechResumed(self._utterances)]    # the early result is void
            ended = [self._end_held()] if self._held is not None else []
            self._utterances += 1
            return ended + [SpeechStarted(self._utterances)]
        if isinstance(event, SpeechPaused):
            return [SpeechPaused(self._joined(event.segment))]
        if isinstance(event, SpeechResumed):
            return [SpeechResumed(self._utterances)]
        self._segment_open = False
        if isinstance(event, SegmentDiscarded):
            if self._held is None:
                self._held = replace(event.segment, number=self._utterances)
                self._held_too_short = True
            return []
        utterance = self._joined(event.segment)
        self._held_too_short = False
        if event.cause == 'silence':
            if self._is_complete is not None and utterance.key == self._completed_key:
                self._held = None
                return [SegmentEnded(utterance, 'silence')]
            self._held = utterance
            return []
        self._held = None
        return [SegmentEnded(utterance, event.cause)]

    def _reads_complete(self) -> bool:
        if self._is_complete is None:
            return False
        return self._held.key == self._completed_key or self._is_complete(self._held)

    def _joined(self, segment: Segment) -> Segment:
        """`segment` as the utterance's: after what is held and the pause between them."""
        if self._held is None:
            return replace(segment, number=self._utterances)
        held = self._held
        pause = self._since_held[:segment.end_sample - len(segment.audio) - held.end_sample]
        return Segment(self._utterances, np.concatenate([held.audio, pause, segment.audio]),
                       held.speech_s + segment.speech_s, segment.end_sample,
                       segment.speech_end_sample, held.noise_samples)

    def _end_held(self):
        held, self._held = self._held, None
        if self._held_too_short:
            self._held_too_short = False
            return SegmentDiscarded(held.number, held.speech_s, held)
        return SegmentEnded(held, 'silence')
