"""Open the face node's ONNX models, failing with a message that says what to do.

The defaults are provisioned by `scripts/setup.sh`; the deliverable's own models (GoldYOLO,
SixDRepNet360) exist on the robot PC only.
"""

from pathlib import Path
from typing import Dict, List, Sequence, Tuple, Union

import onnxruntime

# The robot's models: not obtainable from a package registry, so set-up cannot fetch them.
DELIVERABLE_MODELS = ('face_detection_goldYOLO.onnx', 'face_detection_sixdrepnet360.onnx')


class ModelFileError(Exception):
    """A model file is missing, truncated or not the model the code expects."""


def how_to_get(path: Path) -> str:
    """What to do about a missing or broken model file."""
    if path.name in DELIVERABLE_MODELS:
        return (f'{path.name} is one of the robot\'s own models and cannot be downloaded: copy '
                'it from the robot PC into face_detection/models/ and rebuild, or give its '
                'absolute path (see face_detection/README.md, "Models")')
    return ('provision it with scripts/setup.sh, or: .venv/bin/python scripts/models/provision.py '
            f'--only {path.stem}')


def open_session(path: Union[str, Path], threads: int = 1) -> onnxruntime.InferenceSession:
    """An onnxruntime CPU session on `path`; ModelFileError when the file is unusable."""
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f'model file {path} does not exist; {how_to_get(path)}')
    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    # idle worker threads sleep instead of spinning: the detector's and the head-pose
    # model's pools (and the other nodes') share the robot PC's few cores
    options.add_session_config_entry('session.intra_op.allow_spinning', '0')
    options.log_severity_level = 3
    try:
        return onnxruntime.InferenceSession(str(path), sess_options=options,
                                            providers=['CPUExecutionProvider'])
    except Exception as error:  # noqa: BLE001 - onnxruntime raises several unrelated types
        raise ModelFileError(f'model file {path} is corrupt or truncated ({error}); '
                             f'{how_to_get(path)}') from None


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
