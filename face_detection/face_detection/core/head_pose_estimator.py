"""Head-pose models behind one interface: `estimate(bgr, faces) -> [HeadPose]`.

The backend is chosen from the model file's layout, so the configuration only names the
file: the MediaPipe face mesh (the default, provisioned by set-up) or the deliverable's
SixDRepNet360 (on the robot PC).
"""

from pathlib import Path
from typing import List, Protocol, Union

import numpy as np

from dec_common.core.onnx_sessions import ModelLoadError
from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.face_mesh_head_pose import FaceMeshHeadPose
from face_detection.core.head_pose import HeadPose
from face_detection.core.model_files import describe, open_session, signature
from face_detection.core.sixdrepnet_head_pose import SixDRepNetHeadPose


class HeadPoseEstimator(Protocol):
    """What the node needs of a head-pose model: one pose per face, in order."""

    model_path: Path

    def estimate(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        ...


def load_head_pose_estimator(path: Union[str, Path], threads: int = 1, device: str = 'cpu',
                             allow_fallback: bool = True) -> HeadPoseEstimator:
    """Open `path` on `device` and wrap it in the backend its layout belongs to."""
    session = open_session(path, threads, device, allow_fallback)
    layout = signature(session)
    for backend in (FaceMeshHeadPose, SixDRepNetHeadPose):
        if backend.accepts(layout):
            return backend(session, Path(path))
    raise ModelLoadError(
        f'model file {path} is not a head-pose model this node knows ({describe(layout)}); '
        'expected the MediaPipe face mesh (input [1,192,192,3], 1404 landmark values) or '
        'SixDRepNet360 (input "input" [N,3,224,224], output [N,3] yaw, pitch, roll)')
