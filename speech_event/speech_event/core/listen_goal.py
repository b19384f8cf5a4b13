"""What one /speech_recognition_action goal is waiting for, fed from the audio thread.

The goal's execute callback waits on it; the audio callback tells it about the segments:
the first segment that opens while the goal waits (or the one in progress when the goal
arrives) becomes the goal's segment; if that one is discarded as too short the goal waits
again; when it ends, its transcription is on the way. Every status it passes through is kept,
so the feedback reports each one even when the waiter wakes only after several changes.
"""

import threading
from concurrent.futures import Future
from typing import Optional

from speech_event.core.speech_segmenter import Segment

WAITING, SPEECH, TRANSCRIBING = 'waiting', 'speech', 'transcribing'   # the feedback statuses


class ListenGoal:

    def __init__(self):
        self._changed = threading.Condition()
        self.statuses = [WAITING]      # every status taken, in order; the last is current
        self.segment_number: Optional[int] = None
        self.transcription: Optional[Future] = None

    def speech_started(self, number: int) -> None:
        with self._changed:
            if self.status == WAITING:
                self.segment_number = number
                self._changed_to(SPEECH)

    def speech_discarded(self, number: int) -> None:
        with self._changed:
            if self.status == SPEECH and number == self.segment_number:
                self.segment_number = None
                self._changed_to(WAITING)

    def segment_ended(self, segment: Segment, transcription: Future) -> None:
        with self._changed:
            if self.status == SPEECH and segment.number == self.segment_number:
                self.transcription = transcription
                transcription.add_done_callback(lambda _future: self.wake())
                self._changed_to(TRANSCRIBING)

    @property
    def status(self) -> str:
        return self.statuses[-1]

    def statuses_after(self, count: int) -> list:
        """The statuses taken after the first `count`."""
        with self._changed:
            return self.statuses[count:]

    def wants(self, number: int) -> bool:
        """Whether segment `number` is (or may become) this goal's."""
        with self._changed:
            return self.status == WAITING or number == self.segment_number

    def wake(self) -> None:
        """Something the waiter checks changed (a cancel request)."""
        with self._changed:
            self._changed.notify_all()

    def wait(self, timeout: float) -> None:
        with self._changed:
            self._changed.wait(timeout)

    def _changed_to(self, status: str) -> None:
        self.statuses.append(status)
        self._changed.notify_all()
