"""Peer process of test_speech_recognition_cancel: the real speech_recognition node (VAD,
segmenter, action server, DDS) with only Whisper replaced by a stand-in whose transcription
waits until a gate file exists. A test can then hold a goal in 'transcribing' for as long as
it needs, so what it shows does not depend on Whisper being slower than a cancel round trip.
"""

import os
import sys
import time
from pathlib import Path

from speech_event.core import speech_recognition_setup
from speech_event.speech_event_application import main_speech_recognition

GATE = Path(os.environ['DEC_TRANSCRIPTION_GATE'])


class GatedTranscriber:
    """Says how much audio it was given, once the gate is open."""

    def __call__(self, audio, context=None) -> str:
        while not GATE.exists():
            time.sleep(0.01)
        return f'gated transcription of {len(audio)} samples'

    def warm_up(self) -> None:
        pass


speech_recognition_setup.load_whisper = lambda _config: GatedTranscriber()

if __name__ == '__main__':
    sys.exit(main_speech_recognition(sys.argv))
