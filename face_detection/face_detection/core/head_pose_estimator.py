"""Head-pose models behind one interface: `estimate(bgr, faces) -> [HeadPose]`.

The backend is chosen from the model file's layout, so the configuration only names the
file: the MediaPipe face mesh or WHENet, both provisioned by set-up, or the deliverable's
SixDRepNet360 (on the robot PC). The regressors (WHENet, SixDRepNet360) can take the mirror
pass; the face mesh reads each face once.

`TurnedFaces` puts two together (the default: the face mesh, then WHENet): the first reads
every face, the second again those the first reads turned beyond a yaw or cannot read. On
real labelled faces the mesh is the better near frontal (where mutual gaze is decided) and
WHENet on turned faces, where the mesh is trained on too few (README, "Numbers now").
"""

from pathlib import Path
import math
from typing import List, Protocol, Tuple, Union

import numpy as np
import onnxruntime

from dec_common.core.onnx_sessions import ModelLoadError
from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.face_mesh_head_pose import FaceMeshHeadPose
from face_detection.core.head_pose import HeadPose
from face_detection.core.model_files import describe, open_session, signature
from face_detection.core.sixdrepnet_head_pose import SixDRepNetHeadPose
from face_detection.core.whenet_head_pose import WhenetHeadPose


class HeadPoseEstimator(Protocol):
    """What the node needs of a head-pose model: one pose per face, in order."""

    model_path: Path
    session: onnxruntime.InferenceSession

    def estimate(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        ...


class TurnedFaces:
    """`first` on every face, `turned` again on the faces `first` reads turned by
    `turned_yaw_deg` or more, or cannot read (their pose is `turned`'s)."""

    def __init__(self, first: HeadPoseEstimator, turned: HeadPoseEstimator,
                 turned_yaw_deg: float):
        self.first = first
        self.turned = turned
        self.turned_yaw_deg = turned_yaw_deg
        self.model_path = first.model_path
        self.session = first.session

    @property
    def models(self) -> Tuple[HeadPoseEstimator, HeadPoseEstimator]:
        return self.first, self.turned

    def estimate(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        poses = self.first.estimate(bgr, faces)
        again = [index for index, pose in enumerate(poses)
                 if math.isnan(pose.yaw) or abs(pose.yaw) >= self.turned_yaw_deg]
        if again:
            subset = FaceBoxes(faces.xyxy[again], faces.confidence[again],
                               None if faces.landmarks is None else faces.landmarks[again])
            for index, pose in zip(again, self.turned.estimate(bgr, subset)):
                poses[index] = pose
        return poses


def load_head_pose_estimator(path: Union[str, Path], threads: int = 1, device: str = 'cpu',
                             allow_fallback: bool = True,
                             mirror_pass: bool = True) -> HeadPoseEstimator:
    """Open `path` on `device` and wrap it in the backend its layout belongs to;
    `mirror_pass`: the regressors average each face's pose with its mirror image's."""
    session = open_session(path, threads, device, allow_fallback)
    layout = signature(session)
    if FaceMeshHeadPose.accepts(layout):
        return FaceMeshHeadPose(session, Path(path))
    for backend in (WhenetHeadPose, SixDRepNetHeadPose):
        if backend.accepts(layout):
            return backend(session, Path(path), mirror_pass)
    raise ModelLoadError(
        f'model file {path} is not a head-pose model this node knows ({describe(layout)}); '
        'expected WHENet (input "crops" [N,224,224,3], output [N,3] yaw, pitch, roll), the '
        'MediaPipe face mesh (input [1,192,192,3], 1404 landmark values) or SixDRepNet360 '
        '(input "input" [N,3,224,224], output [N,3] yaw, pitch, roll)')
