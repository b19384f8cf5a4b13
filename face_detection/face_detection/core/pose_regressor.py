"""What the head-pose regressors share (WHENet, SixDRepNet360): a batch of face crops in,
yaw, pitch and roll in degrees out ([N, 3], head_pose's convention), and the mirror pass.

The mirror pass averages a face's pose with the one read on its mirror image. It pays most
on faces turned far (on headpose_dev it lowers WHENet's error by 0.27 deg beyond 60 deg of
yaw, 0.1-0.2 below), and doubles the cost of the faces it reads: from a yaw of 0 every
crop's mirror image goes in the same call; from a larger yaw only the faces read that far
round are read again, mirrored, in a second call."""

from pathlib import Path
from typing import List, Optional

import numpy as np
import onnxruntime

from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.head_pose import HeadPose, mirror_averaged
from face_detection.core.model_files import Signature, dims_match


class PoseRegressor:
    """A subclass names its one input, its dimensions (None: any batch) and the axis of its
    crops' width, and makes the crops."""

    INPUT_NAME: str
    INPUT_DIMS: list
    WIDTH_AXIS: int

    @classmethod
    def accepts(cls, layout: Signature) -> bool:
        inputs, outputs = layout
        return (list(inputs) == [cls.INPUT_NAME]
                and dims_match(inputs[cls.INPUT_NAME], cls.INPUT_DIMS)
                and len(outputs) == 1
                and dims_match(next(iter(outputs.values())), [None, 3]))

    def __init__(self, session: onnxruntime.InferenceSession, model_path: Path,
                 mirror_from_yaw_deg: Optional[float] = 0.0):
        """`mirror_from_yaw_deg`: the mirror pass for faces read at this |yaw| or more (0:
        every face, in the same call); None: no mirror pass."""
        self.session = session
        self.model_path = model_path
        self.mirror_from_yaw_deg = mirror_from_yaw_deg

    def input_tensor(self, bgr: np.ndarray, faces: FaceBoxes) -> np.ndarray:
        raise NotImplementedError

    def estimate(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        if len(faces) == 0:
            return []
        crops = self.input_tensor(bgr, faces)
        if self.mirror_from_yaw_deg is not None and self.mirror_from_yaw_deg <= 0.0:
            # each crop and its mirror image in one call
            both = np.concatenate([crops, self._mirrored(crops)])
            angles = self.session.run(None, {self.INPUT_NAME: both})[0]
            return mirror_averaged(angles[:len(crops)], angles[len(crops):])
        angles = self.session.run(None, {self.INPUT_NAME: crops})[0]
        poses = [HeadPose(float(yaw), float(pitch), float(roll)) for yaw, pitch, roll in angles]
        if self.mirror_from_yaw_deg is None:
            return poses
        turned = np.flatnonzero(np.abs(angles[:, 0]) >= self.mirror_from_yaw_deg)
        if len(turned):
            of_mirror = self.session.run(None, {self.INPUT_NAME: self._mirrored(crops[turned])})[0]
            for index, pose in zip(turned, mirror_averaged(angles[turned], of_mirror)):
                poses[index] = pose
        return poses

    def _mirrored(self, crops: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(np.flip(crops, axis=self.WIDTH_AXIS))
