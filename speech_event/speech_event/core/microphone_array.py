"""A microphone array described as data: names, AudioBuffer channel ids and positions.

Pure Python + numpy; the geometry lives in data/pepper_microphones.yaml and nowhere else.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Tuple

import numpy as np
import yaml


class GeometryError(ValueError):
    """A geometry file that cannot be used; the message names the file and the fault."""


@dataclass(frozen=True)
class MicrophoneArray:
    frame_id: str
    names: Tuple[str, ...]
    channels: Tuple[int, ...]   # naoqi_bridge_msgs/AudioBuffer CHANNEL_* id of each
    positions: np.ndarray       # [microphones, 3] metres in frame_id, rows as `names`

    @property
    def centre(self) -> np.ndarray:
        """The array's centroid, where direction estimates start from."""
        return self.positions.mean(axis=0)


def load_pepper_microphone_array() -> MicrophoneArray:
    """Pepper's array, from the installed package's data/pepper_microphones.yaml."""
    from ament_index_python.packages import get_package_share_directory
    share = Path(get_package_share_directory('speech_event'))
    return load_microphone_array(share / 'data' / 'pepper_microphones.yaml')


def load_microphone_array(path: Path) -> MicrophoneArray:
    """Read a geometry file (see data/pepper_microphones.yaml), microphones in file order."""
    try:
        document = yaml.safe_load(Path(path).read_text())
        frame_id = str(document['frame_id'])
        entries = document['microphones']
        names = tuple(entries)
        channels = tuple(int(entries[name]['channel']) for name in names)
        positions = np.array([entries[name]['position'] for name in names], dtype=float)
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as error:
        raise GeometryError(
            f'microphone geometry {path}: cannot read it ({type(error).__name__}: {error})'
        ) from None
    if len(names) < 2 or positions.shape != (len(names), 3):
        raise GeometryError(
            f'microphone geometry {path}: needs two or more microphones, each with a '
            f'position [x, y, z]')
    if len(set(channels)) != len(channels):
        raise GeometryError(f'microphone geometry {path}: channel ids {channels} repeat')
    return MicrophoneArray(frame_id, names, channels, positions)
