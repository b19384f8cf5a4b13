"""What the head-pose regressors share (WHENet, SixDRepNet360): a batch of face crops in,
yaw, pitch and roll in degrees out ([N, 3], head_pose's convention), and the mirror pass."""

from pathlib import Path
from typing import List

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
                 mirror_pass: bool = True):
        self.session = session
        self.model_path = model_path
        self.mirror_pass = mirror_pass

    def input_tensor(self, bgr: np.ndarray, faces: FaceBoxes) -> np.ndarray:
        raise NotImplementedError

    def estimate(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        if len(faces) == 0:
            return []
        crops = self.input_tensor(bgr, faces)
        if not self.mirror_pass:
            angles = self.session.run(None, {self.INPUT_NAME: crops})[0]
            return [HeadPose(float(yaw), float(pitch), float(roll))
                    for yaw, pitch, roll in angles]
        # each crop and its mirror image in one call
        both = np.concatenate([crops, np.flip(crops, axis=self.WIDTH_AXIS)])
        angles = self.session.run(None, {self.INPUT_NAME: both})[0]
        return mirror_averaged(angles[:len(crops)], angles[len(crops):])
