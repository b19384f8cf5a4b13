"""Open the face node's ONNX models, failing with a message that says what to do.

The defaults are provisioned by `scripts/setup.sh`; the deliverable's own models (GoldYOLO,
SixDRepNet360) exist on the robot PC only.
"""

from pathlib import Path
from typing import Dict, List, Sequence, Tuple, Union

import onnxruntime

from dec_common.core import onnx_sessions

# The robot's models: not obtainable from a package registry, so set-up cannot fetch them.
DELIVERABLE_MODELS = ('face_detection_goldYOLO.onnx', 'face_detection_sixdrepnet360.onnx')


def how_to_get(path: Path) -> str:
    """What to do about a missing or broken model file."""
    if path.name in DELIVERABLE_MODELS:
        return (f'{path.name} is one of the robot\'s own models and cannot be downloaded: copy '
                'it from the robot PC into face_detection/models/ and rebuild, or give its '
                'absolute path (see face_detection/README.md, "Models")')
    return ('provision it with scripts/setup.sh, or: .venv/bin/python scripts/models/provision.py '
            f'--only {path.stem}')


def open_session(path: Union[str, Path], threads: int = 1, device: str = 'cpu',
                 allow_fallback: bool = True) -> onnxruntime.InferenceSession:
    """An onnxruntime session on `path` (see dec_common.core.onnx_sessions for `device`);
    ModelLoadError, saying how to get the file, when it is unusable; DeviceError when the
    device cannot be had."""
    path = Path(path)
    try:
        return onnx_sessions.open_session(path, threads, device, allow_fallback)
    except onnx_sessions.DeviceError:
        raise   # names its own parameter
    except onnx_sessions.ModelLoadError as error:
        raise onnx_sessions.ModelLoadError(f'{error}; {how_to_get(path)}') from None


Signature = Tuple[Dict[str, List], Dict[str, List]]


def signature(session: onnxruntime.InferenceSession) -> Signature:
    """The graph's inputs and outputs: name -> shape (ints, or strings for free dims)."""
    return ({tensor.name: list(tensor.shape) for tensor in session.get_inputs()},
            {tensor.name: list(tensor.shape) for tensor in session.get_outputs()})


def describe(layout: Signature) -> str:
    inputs, outputs = layout
    return f'inputs {inputs}, outputs {outputs}'


def dims_match(shape: Sequence, expected: Sequence) -> bool:
    """Whether `shape` fits `expected`, where None in `expected` accepts any dimension."""
    return len(shape) == len(expected) and all(
        want is None or have == want for have, want in zip(shape, expected))
