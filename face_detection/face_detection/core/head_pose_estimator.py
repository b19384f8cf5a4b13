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
from typing import Callable, List, Optional, Protocol, Tuple, Union

import numpy as np
import onnxruntime

from dec_common.core.onnx_sessions import ModelLoadError
from face_detection.core.face_boxes import FaceBoxes, iou_matrix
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
    `turned_yaw_deg` or more, or cannot read (their pose is `turned`'s).

    `turned` reads such a face on one frame in `turned_every` only: on the frames between, a
    face whose box overlaps the box it read last frame by REUSE_IOU keeps that pose. A turned
    face is never in mutual gaze, and its pose changes little in a frame; the second model
    costs several times the first (WHENet 25 ms a crop against the mesh's 9 here)."""

    REUSE_IOU = 0.5
    TURNED_EVERY = 3

    def __init__(self, first: HeadPoseEstimator, turned: HeadPoseEstimator,
                 turned_yaw_deg: float, turned_every: int = TURNED_EVERY):
        self.first = first
        self.turned = turned
        self.turned_yaw_deg = turned_yaw_deg
        self.turned_every = turned_every
        self.model_path = first.model_path
        self.session = first.session
        self.forget()

    @property
    def models(self) -> Tuple[HeadPoseEstimator, HeadPoseEstimator]:
        return self.first, self.turned

    def forget(self) -> None:
        """No pose is reused on the next frame (after a warm-up pass on a blank image)."""
        # what `turned` gave last frame: (box, pose, frames since it read that box)
        self._last: List[Tuple[np.ndarray, HeadPose, int]] = []

    def estimate(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        poses = self.first.estimate(bgr, faces)
        again = [index for index, pose in enumerate(poses)
                 if math.isnan(pose.yaw) or abs(pose.yaw) >= self.turned_yaw_deg]
        reused = self._reusable(faces.xyxy[again])
        fresh = [index for index, reuse in zip(again, reused) if reuse is None]
        if fresh:
            for index, pose in zip(fresh, self.turned.estimate(bgr, faces.take(fresh))):
                poses[index] = pose
        last = []
        for index, reuse in zip(again, reused):
            age = 0
            if reuse is not None:
                _box, poses[index], age = self._last[reuse]
                age += 1
            last.append((faces.xyxy[index], poses[index], age))
        self._last = last
        return poses

    def _reusable(self, xyxy: np.ndarray) -> List[Optional[int]]:
        """For each box, the last frame's read it may reuse (None: read it again)."""
        if not self._last or len(xyxy) == 0:
            return [None] * len(xyxy)
        overlaps = iou_matrix(xyxy, np.array([box for box, _pose, _age in self._last]))
        reuse: List[Optional[int]] = []
        for row in overlaps:
            best = int(np.argmax(row))
            fresh_enough = self._last[best][2] + 1 < self.turned_every
            reuse.append(best if row[best] >= self.REUSE_IOU and fresh_enough else None)
        return reuse


def configured_head_pose(config, load: Callable[[str, Optional[float]], HeadPoseEstimator],
                         turned_every: int = TurnedFaces.TURNED_EVERY) -> HeadPoseEstimator:
    """The node's head-pose estimator from its parameters (`config`: headPoseModel,
    turnedHeadPoseModel, turnedHeadPoseYaw, headPoseMirrorPass, headPoseMirrorYaw), so that the
    node and the benchmarks compose the same thing; `load(parameter, mirror_from_yaw_deg)`
    opens the model that parameter names."""
    mirror = config.headPoseMirrorYaw if config.headPoseMirrorPass else None
    first = load('headPoseModel', mirror)
    if config.turnedHeadPoseModel in ('', config.headPoseModel):
        return first
    return TurnedFaces(first, load('turnedHeadPoseModel', mirror), config.turnedHeadPoseYaw,
                       turned_every)


def load_head_pose_estimator(path: Union[str, Path], threads: int = 1, device: str = 'cpu',
                             allow_fallback: bool = True,
                             mirror_from_yaw_deg: Optional[float] = 0.0) -> HeadPoseEstimator:
    """Open `path` on `device` and wrap it in the backend its layout belongs to;
    `mirror_from_yaw_deg`: the regressors' mirror pass (pose_regressor), None for none."""
    session = open_session(path, threads, device, allow_fallback)
    layout = signature(session)
    if FaceMeshHeadPose.accepts(layout):
        return FaceMeshHeadPose(session, Path(path))
    for backend in (WhenetHeadPose, SixDRepNetHeadPose):
        if backend.accepts(layout):
            return backend(session, Path(path), mirror_from_yaw_deg)
    raise ModelLoadError(
        f'model file {path} is not a head-pose model this node knows ({describe(layout)}); '
        'expected WHENet (input "crops" [N,224,224,3], output [N,3] yaw, pitch, roll), the '
        'MediaPipe face mesh (input [1,192,192,3], 1404 landmark values) or SixDRepNet360 '
        '(input "input" [N,3,224,224], output [N,3] yaw, pitch, roll)')
