"""Head pose from the MediaPipe face mesh (468 landmarks in 3-D), the default backend.

The model (mediapipe 0.10.21's face_landmark.tflite as ONNX, Apache-2.0) takes a 192 x 192
RGB crop in 0..1 and gives x, y in crop pixels and a relative depth z on the same scale, plus
a face-presence logit. The crop is made as MediaPipe makes it: square, a margin around the
face box, turned so that the eyes are level when the detector gives eye landmarks.

The head's axes come from the landmarks mapped back into the image, rigid ones only (the
jaw, chin and mouth move with speech, as MediaPipe's own rigid landmark basis leaves them
out): left-right from pairs of points mirrored across the face (eye corners, the face
outline from the forehead to the cheekbones), up-down along the midline from the top of the
forehead to below the nose (its principal direction). For pitch nothing marks a face's
"level": the head's frame is tipped by PITCH_OFFSET_DEG, which makes the faces within 30 deg
of yaw of ../shared/data/headpose_dev (AFLW2000-3D labels, WHENet's training convention)
read level on average; on LFW's frontal faces the mesh then reads WHENet's mean pitch.

Beyond about 45 deg of yaw the mesh reads too little turn and, further on, loses the face
(its presence drops): there the fit to CenterFace's five landmarks gives the yaw, and the
whole pose where the mesh gives none (combined_pose).
"""

import dataclasses
import math
from pathlib import Path
from typing import List, Optional

import cv2
import numpy as np
import onnxruntime

from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.face_crops import FaceCrop, eye_line_angle_deg, square_crop
from face_detection.core.head_pose import HeadPose, pose_from_axes
from face_detection.core.landmark_head_pose import pose_from_landmarks
from face_detection.core.model_files import Signature, dims_match

CROP_SIZE = 192
CROP_MARGIN = 1.5
_LANDMARK_COUNT = 468
# below this presence logit (probability 0.5) the crop holds no face the mesh can read
MIN_FACE_PRESENCE_LOGIT = 0.0
# the head frame's tip: zero mean pitch error on headpose_dev's faces within 30 deg of yaw
PITCH_OFFSET_DEG = 16.0
# beyond this yaw the mesh reads too little turn, and the landmarks' fit is used (see README)
TURNED_YAW_DEG = 45.0

# (person's right, person's left) landmark pairs mirrored across the face, none below the
# cheekbones
_MIRRORED_PAIRS = np.array([
    (33, 263), (133, 362),                    # outer and inner eye corners
    (109, 338), (67, 297), (103, 332), (54, 284), (21, 251), (162, 389), (127, 356),
    (234, 454), (93, 323),                    # the face outline, forehead to cheekbones
])
# the midline from the top of the forehead down the nose to below its tip
_MIDLINE = np.array([10, 151, 9, 8, 168, 6, 197, 195, 5, 4, 1, 2])
_LEVELLING = cv2.Rodrigues(np.array([math.radians(PITCH_OFFSET_DEG), 0.0, 0.0]))[0]


class FaceMeshHeadPose:

    def __init__(self, session: onnxruntime.InferenceSession, model_path: Path):
        self.session = session
        self.model_path = model_path
        self._input_name = session.get_inputs()[0].name
        outputs = _output_sizes(session)
        self._landmarks_name = next(name for name, size in outputs.items()
                                    if size == 3 * _LANDMARK_COUNT)
        self._presence_name = next(name for name, size in outputs.items() if size == 1)

    @staticmethod
    def accepts(layout: Signature) -> bool:
        inputs, outputs = layout
        sizes = sorted(int(np.prod(shape)) for shape in outputs.values()
                       if all(isinstance(dim, int) for dim in shape))
        return (len(inputs) == 1
                and dims_match(next(iter(inputs.values())), [1, CROP_SIZE, CROP_SIZE, 3])
                and sizes == [1, 3 * _LANDMARK_COUNT])

    def estimate(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        poses = []
        for index in range(len(faces)):
            landmarks = None if faces.landmarks is None else faces.landmarks[index]
            crop = square_crop(bgr, faces.xyxy[index], CROP_MARGIN, CROP_SIZE,
                               eye_line_angle_deg(landmarks))
            mesh = self.mesh_in_image(crop)
            poses.append(combined_pose(None if mesh is None else pose_from_mesh(mesh),
                                       landmarks))
        return poses

    def mesh_in_image(self, crop: FaceCrop):
        """The 468 landmarks in image pixels (z on the same scale), None when no face."""
        rgb = cv2.cvtColor(crop.pixels, cv2.COLOR_BGR2RGB)
        landmarks, presence_logit = self.session.run(
            [self._landmarks_name, self._presence_name],
            {self._input_name: rgb[np.newaxis].astype(np.float32) / 255.0})
        if float(presence_logit.reshape(-1)[0]) < MIN_FACE_PRESENCE_LOGIT:
            return None
        points = landmarks.reshape(_LANDMARK_COUNT, 3).astype(np.float64)
        in_image = np.empty_like(points)
        in_image[:, :2] = points[:, :2] @ crop.to_image[:, :2].T + crop.to_image[:, 2]
        in_image[:, 2] = points[:, 2] * crop.image_pixels_per_crop_pixel
        return in_image


def pose_from_mesh(mesh: np.ndarray) -> HeadPose:
    """Head pose from the 468 landmarks (x right, y down, z away from the camera)."""
    toward_left_ear = _unit((mesh[_MIRRORED_PAIRS[:, 1]] - mesh[_MIRRORED_PAIRS[:, 0]]).mean(0))
    midline = mesh[_MIDLINE] - mesh[_MIDLINE].mean(0)
    direction = np.linalg.svd(midline, full_matrices=False)[2][0]
    # the sign: from the forehead toward the nose
    toward_chin = direction if direction.dot(mesh[_MIDLINE[-1]] - mesh[_MIDLINE[0]]) > 0 \
        else -direction
    toward_chin = _unit(toward_chin - toward_chin.dot(toward_left_ear) * toward_left_ear)
    axes = np.column_stack([toward_left_ear, toward_chin,
                            np.cross(toward_left_ear, toward_chin)])
    # tip the head's frame about its own left-right axis, so that frontal faces read level
    return pose_from_axes(axes @ _LEVELLING)


def combined_pose(mesh_pose: Optional[HeadPose],
                  landmarks: Optional[np.ndarray]) -> HeadPose:
    """The mesh's pose, except for faces the five landmarks put beyond TURNED_YAW_DEG: their
    yaw where the mesh reads the face turned that far the same way but less, and their whole
    pose where the mesh read no face. Unknown where neither says anything."""
    if mesh_pose is not None and abs(mesh_pose.yaw) < TURNED_YAW_DEG:
        return mesh_pose
    landmark_pose = None if landmarks is None else pose_from_landmarks(landmarks)
    turned = landmark_pose is not None and abs(landmark_pose.yaw) >= TURNED_YAW_DEG
    if mesh_pose is None:
        # a face the mesh cannot read and the landmarks call frontal is no readable face
        return landmark_pose if turned else HeadPose.unknown()
    if turned and mesh_pose.yaw * landmark_pose.yaw > 0 and \
            abs(landmark_pose.yaw) > abs(mesh_pose.yaw):
        return dataclasses.replace(mesh_pose, yaw=landmark_pose.yaw)
    return mesh_pose


def _output_sizes(session: onnxruntime.InferenceSession):
    return {tensor.name: int(np.prod(tensor.shape)) for tensor in session.get_outputs()}


def _unit(vector: np.ndarray) -> np.ndarray:
    return vector / max(float(np.linalg.norm(vector)), 1e-9)
