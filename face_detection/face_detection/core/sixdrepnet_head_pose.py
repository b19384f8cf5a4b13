"""Head pose from SixDRepNet360: the deliverable's `face_detection_sixdrepnet360.onnx`.

A PINTO model zoo export (6DRepNet, MIT) with the 6-D representation -> rotation matrix ->
Euler angles step inside the graph: input `input` [N, 3, 224, 224] RGB in 0..1 normalised
with the ImageNet mean and deviation, output [N, 3] yaw, pitch, roll in degrees in 6DRepNet's
sign convention (the one `head_pose` documents). All faces of a frame go through in one batch.
The crop is the ROS 1 system's: the box grown by 1.2, resized to 224 x 224. With the mirror
pass each crop's mirror image goes through in the same batch and their poses are averaged.
"""

import cv2
import numpy as np

from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.face_crops import expanded_box_crop
from face_detection.core.pose_regressor import PoseRegressor

INPUT_NAME = 'input'
CROP_SIZE = 224
CROP_MARGIN = 1.2
_IMAGENET_MEAN = np.array([0.485, 0.456, 0.406], np.float32)
_IMAGENET_STD = np.array([0.229, 0.224, 0.225], np.float32)


class SixDRepNetHeadPose(PoseRegressor):

    INPUT_NAME = INPUT_NAME
    INPUT_DIMS = [None, 3, CROP_SIZE, CROP_SIZE]
    WIDTH_AXIS = 3          # [N, 3, H, W]

    def input_tensor(self, bgr: np.ndarray, faces: FaceBoxes) -> np.ndarray:
        crops = [expanded_box_crop(bgr, box, CROP_MARGIN, CROP_SIZE).pixels
                 for box in faces.xyxy]
        rgb = np.stack([cv2.cvtColor(crop, cv2.COLOR_BGR2RGB) for crop in crops])
        normalised = (rgb.astype(np.float32) / 255.0 - _IMAGENET_MEAN) / _IMAGENET_STD
        return normalised.transpose(0, 3, 1, 2)
