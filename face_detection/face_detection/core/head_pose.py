"""Head pose: the angles, their sign convention and the mutual gaze rule.

Angles are degrees of the head relative to the line of sight from the camera to the face,
so 0, 0, 0 is a face looking straight into the lens wherever it is in the image. The signs
follow 6DRepNet's (and so the deliverable's SixDRepNet360's) as its reference drawing shows:
- yaw > 0: the person turns to their right (the nose moves toward the image's left);
- pitch > 0: the person looks up;
- roll > 0: the head tilts clockwise as seen in the image (toward the person's left
  shoulder).
They are the intrinsic Y-X-Z Euler angles of the head's axes in the optical frame (x right,
y down, z forward): R = Ry(yaw) Rx(-pitch) Rz(roll). NaN means the pose is unknown.
"""

import math
from dataclasses import dataclass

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
    """The head's angles from its axes in the optical frame, the columns of `rotation`:
    toward the person's left ear, toward the chin, and out of the back of the head."""
    yaw = math.atan2(rotation[0, 2], rotation[2, 2])
    pitch = math.asin(float(np.clip(rotation[1, 2], -1.0, 1.0)))
    roll = math.atan2(rotation[1, 0], rotation[1, 1])
    return HeadPose(math.degrees(yaw), math.degrees(pitch), math.degrees(roll))


def axes_from_pose(pose: HeadPose) -> np.ndarray:
    """The inverse of pose_from_axes: the head's axes (columns) in the optical frame."""
    yaw, pitch, roll = (math.radians(angle) for angle in (pose.yaw, pose.pitch, pose.roll))
    return _about(1, yaw) @ _about(0, -pitch) @ _about(2, roll)


def _about(axis: int, angle: float) -> np.ndarray:
    """The right-handed rotation by `angle` radians about optical-frame axis 0, 1 or 2."""
    rotation_vector = np.zeros(3)
    rotation_vector[axis] = angle
    return cv2.Rodrigues(rotation_vector)[0]
