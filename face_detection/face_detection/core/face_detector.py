"""Face detectors behind one interface: `detect(bgr) -> FaceBoxes` in image pixels.

The backend is chosen from the model file's inputs and outputs, so the configuration only
names the file: CenterFace (the default, provisioned by set-up) or the deliverable's
GoldYOLO head detector (on the robot PC).
"""

from pathlib import Path
from typing import Protocol, Union

import numpy as np

from dec_common.core.onnx_sessions import ModelLoadError
from face_detection.core.centerface_detector import CenterFaceDetector
from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.goldyolo_detector import GoldYoloDetector
from face_detection.core.model_files import describe, open_session, signature


class FaceDetector(Protocol):
    """What the node needs of a face detector."""

    model_path: Path
    # whether a smaller image costs less (so searching regions beats the whole frame); such
    # a detector also takes detect(bgr, max_scale) to read an image scaled down
    cost_follows_pixels: bool

    def detect(self, bgr: np.ndarray) -> FaceBoxes:
        ...


def load_face_detector(path: Union[str, Path], confidence_threshold: float,
                       threads: int = 1, device: str = 'cpu',
                       allow_fallback: bool = True) -> FaceDetector:
    """Open `path` on `device` and wrap it in the backend its layout belongs to."""
    session = open_session(path, threads, device, allow_fallback)
    layout = signature(session)
    for backend in (CenterFaceDetector, GoldYoloDetector):
        if backend.accepts(layout):
            return backend(session, Path(path), confidence_threshold)
    raise ModelLoadError(
        f'model file {path} is not a face detector this node knows ({describe(layout)}); '
        'expected CenterFace (input [N,3,H,W], outputs heatmap, scale, offset, landmarks) or '
        'GoldYOLO (input [1,3,480,640], output rows [batch, class, x1, y1, x2, y2, score])')
