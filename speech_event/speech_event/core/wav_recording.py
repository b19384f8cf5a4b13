"""Write microphone audio to 16-bit PCM WAV files: one multi-channel file, or one mono file
per microphone. Pure Python + numpy, no ROS.

The files are opened when the recording is made, so an unwritable path shows at once. The
headers are rewritten after every write (the standard `wave` module does that), so the
files are valid WAV at all times, even if the process is killed; `close()` finalises them.
"""

import wave
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np


def recording_paths(prefix: str, microphone_names: Sequence[str],
                    split_channels: bool) -> List[Path]:
    """`<prefix>.wav`, or `<prefix>_<microphone>.wav` per microphone (lower case)."""
    if split_channels:
        return [Path(f'{prefix}_{name.lower()}.wav') for name in microphone_names]
    return [Path(f'{prefix}.wav')]


class WavRecording:
    """int16 samples [channels, n] in, WAV files out, up to `max_duration_s`.

    With one path, all channels go into it in their row order; with one path per channel,
    row i goes to path i. The sample rate is that of the first write.
    """

    def __init__(self, paths: Sequence[Path], n_channels: int, max_duration_s: float):
        if len(paths) not in (1, n_channels):
            raise ValueError(f'{len(paths)} paths for {n_channels} channels')
        self.paths = [Path(p) for p in paths]
        self._n_channels = n_channels
        self._max_duration_s = max_duration_s
        self._files = []
        for path in self.paths:
            try:
                self._files.append(open(path, 'wb'))
            except OSError as error:
                self._close_files()
                raise OSError(f'cannot write {path}: {error.strerror}') from None
        self._writers: List[wave.Wave_write] = []
        self.sample_rate: Optional[int] = None
        self.frames_written = 0
        self.closed = False

    @property
    def max_frames(self) -> Optional[int]:
        return None if self.sample_rate is None else round(self._max_duration_s
                                                           * self.sample_rate)

    def write(self, pcm: np.ndarray, sample_rate: int) -> None:
        """Append `pcm` (int16 [channels, n]); finalise the files on reaching the limit."""
        if self.closed:
            return
        if self.sample_rate is None:
            self._start(sample_rate)
        elif sample_rate != self.sample_rate:
            raise ValueError(f'audio at {sample_rate} Hz, the recording is at '
                             f'{self.sample_rate} Hz')
        if pcm.shape[0] != self._n_channels:
            raise ValueError(f'{pcm.shape[0]} channels, the recording has {self._n_channels}')
        pcm = pcm[:, :self.max_frames - self.frames_written]
        rows = [pcm] if len(self._writers) == 1 else [pcm[i:i + 1] for i in range(len(pcm))]
        for writer, part in zip(self._writers, rows):
            # WAV is little-endian and frame-major: one frame holds every channel's sample.
            writer.writeframes(np.ascontiguousarray(part.T, dtype='<i2').tobytes())
        self.frames_written += pcm.shape[1]
        if self.frames_written >= self.max_frames:
            self.close()

    def close(self) -> bool:
        """Finalise the files; return False (and remove them) when nothing was written."""
        if not self.closed:
            self.closed = True
            for writer in self._writers:
                writer.close()
            self._close_files()
            if not self.frames_written:
                for path in self.paths:
                    path.unlink(missing_ok=True)
        return self.frames_written > 0

    def _start(self, sample_rate: int) -> None:
        self.sample_rate = sample_rate
        channels_per_file = self._n_channels if len(self._files) == 1 else 1
        for file in self._files:
            writer = wave.open(file, 'wb')
            writer.setnchannels(channels_per_file)
            writer.setsampwidth(2)
            writer.setframerate(sample_rate)
            self._writers.append(writer)

    def _close_files(self) -> None:
        for file in self._files:
            file.close()
