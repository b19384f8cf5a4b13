"""Turn naoqi AudioBuffer contents into per-microphone signals, checking them, and join
consecutive buffers into the windows an estimate analyses (their sample times come from
stream_clock).

Pure numpy: the nodes pass the message fields in and get arrays or an AudioFormatError
whose message says what was wrong, for a throttled warning. Nothing here assumes an order
of the channels: they are looked up by id in the message's channel_map (microphone_ids).
"""

from collections import deque
from dataclasses import dataclass, replace
from typing import Deque, List, Optional, Sequence

import numpy as np

INT16_FULL_SCALE = 32768.0

# naoqi_driver2 labels ALAudioDevice's four channels [3, 5, 0, 2] when the robot's
# RobotConfig/Head/Device/Micro/Version is non-zero and [0, 2, 1, 4] when it is 0
# (src/event/audio.cpp:46-71; the ids are AudioBuffer.msg's: 0 front left, 2 front right,
# 3 rear left, 5 rear right). The buffer is ALAudioDevice's either way, and Pepper's
# array is the same square with either value (Aldebaran's module-robot-detect reads 0 and 1
# as the same tangential square), its channels rear-left, rear-right, front-left,
# front-right (ODAS's pepper.cfg, CSSR4Africa's AudioCustomMsg): the second labelling names
# the same microphones as the first. Read from the drivers' sources, not on a robot
# (../shared/research/drivers.md).
NAOQI_CHANNEL_MAP = (3, 5, 0, 2)
NAOQI_MICRO_VERSION_0_CHANNEL_MAP = (0, 2, 1, 4)
# The spec's AudioBuffer: 4096 samples per channel (85 ms at 48 kHz; spec D4.3.2), the unit of
# num_chunks_for_localization. NAOqi's documentation gives 170 ms buffers by default:
# durations are counted in samples, so either gives the same windows.
SPEC_CHUNK_SAMPLES = 4096


class AudioFormatError(ValueError):
    """A buffer that cannot be used; the message names the problem."""


@dataclass(frozen=True)
class AudioChunk:
    """Samples of the wanted channels, rows in the order asked for, full scale = 1.0."""

    samples: np.ndarray   # float32 [channels, n]
    sample_rate: int
    stamp_ns: int         # time of the first sample
    speech_chunks: int = 0    # VAD chunks of it a speech gate heard as speech

    @property
    def duration_s(self) -> float:
        return self.samples.shape[1] / self.sample_rate

    @property
    def end_ns(self) -> int:
        """Time just after the last sample."""
        return self.stamp_ns + int(round(self.duration_s * 1e9))


def decode_buffer(data, channel_map: Sequence[int], sample_rate: int,
                  wanted_channels: Sequence[int], expected_rate: int) -> np.ndarray:
    """De-interleave `data` (int16, frame-major) and keep `wanted_channels` (channel ids):
    float32 [channels, n], full scale 1.0."""
    if sample_rate != expected_rate:
        raise AudioFormatError(
            f'audio at {sample_rate} Hz, expected {expected_rate} Hz (input sample rate '
            f'parameter); buffer skipped')
    return deinterleave(data, channel_map, wanted_channels).astype(np.float32) / \
        INT16_FULL_SCALE


def microphone_ids(channel_map: Sequence[int]) -> List[int]:
    """The microphone (AudioBuffer id) at each position of a buffer labelled `channel_map`:
    the labels themselves, but for naoqi_driver2's second labelling (see above)."""
    channel_map = list(channel_map)
    if tuple(channel_map) == NAOQI_MICRO_VERSION_0_CHANNEL_MAP:
        return list(NAOQI_CHANNEL_MAP)
    return channel_map


def deinterleave(data, channel_map: Sequence[int], wanted_channels: Sequence[int]) -> np.ndarray:
    """The int16 samples of `wanted_channels` (channel ids), [channels, n] in that order."""
    channel_map = microphone_ids(channel_map)
    if not channel_map:
        raise AudioFormatError('audio buffer with an empty channel_map; skipped')
    samples = np.asarray(data, dtype=np.int16)
    if samples.size == 0:
        raise AudioFormatError('empty audio buffer; skipped')
    if samples.size % len(channel_map):
        raise AudioFormatError(
            f'audio buffer of {samples.size} samples is not a whole number of '
            f'{len(channel_map)}-channel frames (truncated?); skipped')
    missing = [c for c in wanted_channels if c not in channel_map]
    if missing:
        raise AudioFormatError(
            f'audio buffer lacks channel(s) {missing} (channel_map {channel_map}; '
            f'naoqi_driver sends {list(NAOQI_CHANNEL_MAP)} or '
            f'{list(NAOQI_MICRO_VERSION_0_CHANNEL_MAP)}); skipped')
    frames = samples.reshape(-1, len(channel_map))
    rows = [channel_map.index(c) for c in wanted_channels]
    return frames[:, rows].T


def rms(samples: np.ndarray) -> float:
    """Root-mean-square level, full scale 1.0."""
    return float(np.sqrt(np.mean(np.square(samples, dtype=np.float64)))) if samples.size else 0.0


@dataclass(frozen=True)
class AudioWindow:
    """Consecutive chunks joined: what one localization estimate analyses."""

    samples: np.ndarray       # float32 [channels, n]
    start_ns: int             # time of the first sample
    end_ns: int               # time just after the last sample
    continues_previous: bool  # the audio ran on unbroken since the previous window
    speech: Optional[bool] = None   # whether the VAD heard speech in it (None: not asked)
    speech_chunks: int = 0    # of its buffers' VAD chunks, those heard as speech

    @property
    def centre_ns(self) -> int:
        return (self.start_ns + self.end_ns) // 2


class WindowScheduler:
    """Keeps the last `window_samples` samples and hands out a window of them every
    `period_s` of audio time, so the estimates follow the audio, not the wall clock or the
    driver's buffer size (a replay at any speed, or buffers of 85 or 170 ms, give the same
    windows). `reset()` after a gap starts the accumulation over."""

    def __init__(self, window_samples: int, period_s: float):
        self._window_samples = int(window_samples)
        self._chunks: Deque[AudioChunk] = deque()
        self._held = 0                     # samples in self._chunks
        self._period_ns = int(round(period_s * 1e9))
        self._next_due_ns: Optional[int] = None
        self._continuous = False

    def reset(self) -> None:
        self._chunks.clear()
        self._held = 0
        self._next_due_ns = None
        self._continuous = False

    def restart_after_gap(self, retimed_chunks: int, shift_ns: int) -> None:
        """A gap came before the last `retimed_chunks` chunks, which were timed as if there
        were none: keep only them, `shift_ns` later, and accumulate from there."""
        kept = list(self._chunks)[-retimed_chunks:] if retimed_chunks else []
        self.reset()
        for chunk in kept:
            self._keep(replace(chunk, stamp_ns=chunk.stamp_ns + shift_ns))

    def _keep(self, chunk: AudioChunk) -> None:
        self._chunks.append(chunk)
        self._held += chunk.samples.shape[1]
        # the oldest chunk goes once the others hold a whole window without it
        while self._held - self._chunks[0].samples.shape[1] >= self._window_samples:
            self._held -= self._chunks.popleft().samples.shape[1]

    def add(self, chunk: AudioChunk) -> Optional[AudioWindow]:
        """Take `chunk`; return a window when one is due, else None."""
        self._keep(chunk)
        end_ns = chunk.end_ns
        if self._held < self._window_samples:
            return None
        if self._next_due_ns is None:
            self._next_due_ns = end_ns
        if end_ns < self._next_due_ns:
            return None
        # Due times advance by whole periods, so that the average rate is the one asked for
        # although windows end on chunk boundaries; after falling behind, start afresh.
        self._next_due_ns += self._period_ns
        if self._next_due_ns <= end_ns:
            self._next_due_ns = end_ns + self._period_ns
        samples = np.concatenate([c.samples for c in self._chunks], axis=1)
        excess = samples.shape[1] - self._window_samples
        window = AudioWindow(samples[:, excess:],
                             self._chunks[0].stamp_ns + round(excess * 1e9 / chunk.sample_rate),
                             end_ns, self._continuous,
                             speech_chunks=sum(c.speech_chunks for c in self._chunks))
        self._continuous = True
        return window
