"""Head pose: the angles, their sign convention and the mutual gaze rule.

Angles are degrees of the head relative to the line of sight from the camera to the face,
so 0, 0, 0 is a face looking straight into the lens wherever it is in the image. Every
backend reports them in one convention, 6DRepNet's (the deliverable's SixDRepNet360's, and
AFLW2000-3D's `Pose_Para`, WHENet's training labels):
- yaw > 0: the person turns to their right (the nose moves toward the image's left);
- pitch > 0: the person looks up;
- roll > 0: the head tilts clockwise as seen in the image (toward the person's left
  shoulder);
- composed as R = Rz(roll) Ry(yaw) Rx(pitch) with right-handed rotations about the axes of a
  frame x right, y up, z toward the camera (6DRepNet `utils.get_R`); R is the transpose of
  the head's rotation in that frame. Near frontal this is any order's reading; on turned
  faces the order matters by tens of degrees in pitch and roll.
NaN means the pose is unknown.
"""

import math
from dataclasses import dataclass
from typing import List

import cv2
import numpy as np


@dataclass(frozen=True)
class HeadPose:
    yaw: float
    pitch: float
    roll: float

    @staticmethod
    def unknown() -> 'HeadPose':
        return HeadPose(math.nan, math.nan, math.nan)


def is_mutual_gaze(pose: HeadPose, max_angle_deg: float) -> bool:
    """|yaw|, |pitch| and |roll| all within the threshold (an unknown pose never is)."""
    return all(abs(angle) <= max_angle_deg for angle in (pose.yaw, pose.pitch, pose.roll))


def pose_from_axes(rotation: np.ndarray) -> HeadPose:
    """The head's angles from its axes in the optical frame (x right, y down, z forward), the
    columns of `rotation`: toward the person's left ear, toward the chin, and out of the back
    of the head (the identity for a frontal face)."""
    matrix = _convention_matrix(rotation)
    yaw = math.asin(float(np.clip(-matrix[2, 0], -1.0, 1.0)))
    pitch = math.atan2(matrix[2, 1], matrix[2, 2])
    roll = math.atan2(matrix[1, 0], matrix[0, 0])
    return HeadPose(math.degrees(yaw), math.degrees(pitch), math.degrees(roll))


def axes_from_pose(pose: HeadPose) -> np.ndarray:
    """The inverse of pose_from_axes: the head's axes (columns) in the optical frame."""
    return _convention_matrix(rotation_matrix(pose))


def rotation_matrix(pose: HeadPose) -> np.ndarray:
    """R = Rz(roll) Ry(yaw) Rx(pitch), 6DRepNet's matrix of the pose."""
    yaw, pitch, roll = (math.radians(angle) for angle in (pose.yaw, pose.pitch, pose.roll))
    return _about(2, roll) @ _about(1, yaw) @ _about(0, pitch)


def geodesic_error_deg(estimate: HeadPose, truth: HeadPose) -> float:
    """The angle of the rotation between two poses: unlike the Euler angles' errors, well
    conditioned at every yaw."""
    relative = rotation_matrix(estimate).T @ rotation_matrix(truth)
    return math.degrees(math.acos(float(np.clip((np.trace(relative) - 1) / 2, -1.0, 1.0))))


def mirror_averaged(direct: np.ndarray, of_mirror: np.ndarray) -> List[HeadPose]:
    """Test-time mirroring: the poses read on the crops ([N, 3] yaw, pitch, roll) averaged
    with the mirrored poses read on their mirror images; yaw by its circular mean, as a
    full-range model's yaw wraps at 180 degrees."""
    yaw = np.radians(direct[:, 0]), np.radians(-of_mirror[:, 0])
    mean_yaw = np.degrees(np.arctan2(np.sin(yaw[0]) + np.sin(yaw[1]),
                                     np.cos(yaw[0]) + np.cos(yaw[1])))
    pitch = (direct[:, 1] + of_mirror[:, 1]) / 2
    roll = (direct[:, 2] - of_mirror[:, 2]) / 2
    return [HeadPose(float(y), float(p), float(r)) for y, p, r in zip(mean_yaw, pitch, roll)]


def _convention_matrix(matrix: np.ndarray) -> np.ndarray:
    """Between the head's axes in the optical frame and 6DRepNet's R (its own inverse): the
    axes' transpose, from y down and z forward to y up and z toward the camera."""
    return _OPTICAL_TO_CONVENTION @ matrix.T @ _OPTICAL_TO_CONVENTION


_OPTICAL_TO_CONVENTION = np.diag([1.0, -1.0, -1.0])


def _about(axis: int, angle: float) -> np.ndarray:
    """The right-handed rotation by `angle` radians about axis 0, 1 or 2."""
    rotation_vector = np.zeros(3)
    rotation_vector[axis] = angle
    return cv2.Rodrigues(rotation_vector)[0]
