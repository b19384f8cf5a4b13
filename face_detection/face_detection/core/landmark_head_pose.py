"""Head pose from the five landmarks CenterFace gives (eyes, nose tip, mouth corners), for the
strongly turned faces the face mesh reads too little of or drops.

A rigid mean face of those five points is fitted to them under weak perspective (scale and
shift solved in closed form, the three angles by Gauss-Newton). Five points say little about
pitch and nothing about the face's own shape, so this is a fallback: the face mesh remains
the head pose wherever it reads the face (see face_mesh_head_pose.combined_pose).
"""

import math

import cv2
import numpy as np

from face_detection.core.head_pose import HeadPose, axes_from_pose, pose_from_axes

# The five points in the head's frame (x toward the left ear, y toward the chin, z out of the
# back of the head), in eye-centre distances: the face mesh's own 3-D points (eye centres as
# the mean of each eye's contour, nose tip 1, mouth corners 61 / 291), averaged over 201
# faces read at under 20 deg of yaw (99 LFW faces at 100 px, the package photos, and the
# mirror image of each), centred on their mean.
LANDMARK_MODEL = np.array([
    (-0.352, -0.381, 0.111),    # right eye
    (0.354, -0.380, 0.111),     # left eye
    (0.001, 0.030, -0.317),     # nose tip
    (-0.292, 0.367, 0.048),     # right mouth corner
    (0.289, 0.364, 0.047),      # left mouth corner
])
# the pitch the fit reads on the frontal faces of LFW (mean of 99): the head's frame is
# tipped by that much, as the mesh's is by face_mesh_head_pose.PITCH_OFFSET_DEG
LANDMARK_PITCH_OFFSET_DEG = 2.8
_LEVELLING = cv2.Rodrigues(np.array([math.radians(LANDMARK_PITCH_OFFSET_DEG), 0.0, 0.0]))[0]
_ITERATIONS = 20
_STEP_RAD = 1e-4


def pose_from_landmarks(landmarks: np.ndarray) -> HeadPose:
    """The head pose that the five landmarks ([5, 2] image pixels: right eye, left eye, nose
    tip, right and left mouth corner, the person's right and left) fit best; unknown when
    they are degenerate (eyes on one point)."""
    points = np.asarray(landmarks, np.float64).reshape(5, 2)
    eye_line = points[1] - points[0]
    if np.linalg.norm(eye_line) < 1.0:
        return HeadPose.unknown()
    angles = np.array([0.0, 0.0, math.atan2(eye_line[1], eye_line[0])])
    for _ in range(_ITERATIONS):
        residual = _residual(angles, points)
        jacobian = np.column_stack([
            (_residual(angles + step, points) - residual) / _STEP_RAD
            for step in np.eye(3) * _STEP_RAD])
        update = np.linalg.lstsq(jacobian, -residual, rcond=None)[0]
        angles += update
        if np.abs(update).max() < 1e-6:
            break
    axes = axes_from_pose(HeadPose(*np.degrees(angles)))
    return pose_from_axes(axes @ _LEVELLING)


def _residual(angles: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Image residuals of the model turned by `angles` (radians), best scale and shift."""
    projected = (LANDMARK_MODEL @ axes_from_pose(HeadPose(*np.degrees(angles))).T)[:, :2]
    projected -= projected.mean(0)
    centred = points - points.mean(0)
    scale = float((projected * centred).sum() / max(float((projected ** 2).sum()), 1e-12))
    return (scale * projected - centred).ravel()
