"""Counters of the speech_recognition node and their /diagnostics report (1 Hz, published by
dec_common.diagnostics).

The counters are cumulative; the published status adds the rates over the last period, so
a monitor sees both "how much so far" and "what is happening now".
"""

import threading
from dataclasses import dataclass, fields, replace
from typing import Optional

from dec_common.diagnostics import OK, WARN, Report


@dataclass
class RecognitionCounts:
    messages: int = 0                # AudioBuffers used
    audio_s: float = 0.0             # audio in them
    bad_buffers: int = 0             # skipped: wrong rate, channels, empty, truncated
    gaps: int = 0                    # discontinuities in the stamps
    vad_chunks: int = 0
    vad_gated: int = 0               # chunks below intensity_threshold, not scored
    vad_s: float = 0.0               # time in the VAD model
    segments_started: int = 0
    segments_discarded: int = 0      # shorter than min_speech_duration
    segments_transcribed: int = 0
    early_results_used: int = 0      # transcriptions ready before the segment ended
    transcription_s: float = 0.0     # denoising + Whisper, all segments
    transcribed_audio_s: float = 0.0
    last_latency_s: float = 0.0      # segment end -> text, last segment
    beamformed: int = 0              # transcriptions of the array steered at the speaker
    one_microphone: int = 0          # utterances heard on one microphone: the array incomplete
    last_azimuth_deg: float = float('nan')   # where the last beamformed utterance came from
    noise_learned_s: float = 0.0     # the robot's noise learned for MVDR (seeded included)


class RecognitionStats:
    """Counters updated from the audio, worker and action threads."""

    def __init__(self):
        self._lock = threading.Lock()
        self._counts = RecognitionCounts()

    def add(self, **increments) -> None:
        with self._lock:
            for name, value in increments.items():
                setattr(self._counts, name, getattr(self._counts, name) + value)

    def set(self, **values) -> None:
        with self._lock:
            for name, value in values.items():
                setattr(self._counts, name, value)

    def snapshot(self) -> RecognitionCounts:
        with self._lock:
            return replace(self._counts)


def recognition_report(counts: RecognitionCounts, previous: Optional[RecognitionCounts],
                       period_s: float, enabled: bool, mode: str) -> Report:
    """Level, message and values; `previous` is the snapshot one period earlier."""
    previous = previous or RecognitionCounts()
    rate = {f.name: (getattr(counts, f.name) - getattr(previous, f.name)) / period_s
            for f in fields(RecognitionCounts)}
    level, message = _level(counts, previous, rate, enabled)
    values = dict([
        ('mode', mode),
        ('enabled', str(enabled).lower()),
        ('input messages per s', f"{rate['messages']:.1f}"),
        ('input audio s per s', f"{rate['audio_s']:.2f}"),
        ('bad buffers', str(counts.bad_buffers)),
        ('gaps', str(counts.gaps)),
        ('vad ms per chunk', f'{1e3 * counts.vad_s / max(counts.vad_chunks, 1):.3f}'),
        ('vad chunks gated', str(counts.vad_gated)),
        ('segments started', str(counts.segments_started)),
        ('segments discarded', str(counts.segments_discarded)),
        ('segments transcribed', str(counts.segments_transcribed)),
        ('early results used', str(counts.early_results_used)),
        ('transcription real-time factor',
         f'{counts.transcription_s / max(counts.transcribed_audio_s, 1e-9):.3f}'),
        ('transcription s (mean)',
         f'{counts.transcription_s / max(counts.segments_transcribed, 1):.3f}'),
        ('latency after segment end s (last)', f'{counts.last_latency_s:.3f}'),
        ('beamformed', str(counts.beamformed)),
        ('one microphone', str(counts.one_microphone)),
        ('last azimuth deg', f'{counts.last_azimuth_deg:.1f}'),
        ('robot noise learned (s)', f'{counts.noise_learned_s:.1f}'),
    ])
    return level, message, values


def _level(counts, previous, rate, enabled):
    if not enabled:
        return OK, 'paused (/speech_event/set_enabled)'
    if counts.bad_buffers > previous.bad_buffers:
        return WARN, 'unusable audio buffers skipped'
    if rate['messages'] == 0:
        return WARN, 'no audio'
    if counts.gaps > previous.gaps:
        return WARN, 'gaps in the audio'
    return OK, 'listening'
