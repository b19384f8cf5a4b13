"""REP-155's face_<id> and gaze_<id> frames from face_detection's head pose.

face_detection gives the face centre in the colour camera's optical frame (x right, y down,
z forward, metres) and the head pose in degrees relative to looking straight into the camera
(yaw > 0: the person turns to their right; pitch > 0: looks up; roll > 0: the head tilts
clockwise in the image).

REP-155's face frame: origin at the face (here the face-box centre at its depth, close to
the sellion), x out of the face, z towards the scalp, parented to the sensor frame. Its gaze
frame: at the same origin, z along the gaze (here the head's x: no eye gaze is estimated),
x right and y down (optical convention).
"""

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

# the face frame of a person looking straight into the camera, in the optical frame:
# x (out of the face) = -z_optical, y (the person's left, the image's right) = x_optical,
# z (up) = -y_optical; columns are the face axes
_FACING_CAMERA = np.array([[0.0, 1.0, 0.0],
                           [0.0, 0.0, -1.0],
                           [-1.0, 0.0, 0.0]])
# the gaze axes in the face frame: x = -y_face (the person's right), y = -z_face (down),
# z = x_face (forward)
_GAZE_IN_FACE = np.array([[0.0, 0.0, 1.0],
                          [-1.0, 0.0, 0.0],
                          [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Frame:
    """A transform from the parent (camera optical) frame: translation in metres and
    rotation as a quaternion (x, y, z, w)."""

    translation: Tuple[float, float, float]
    rotation: Tuple[float, float, float, float]


def _rotation_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rotation_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rotation_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def face_rotation(yaw_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """The face axes in the optical frame (columns x, y, z).

    Turning to one's right turns x towards -y (about z, negative), looking up turns x
    towards +z (about y, negative), a clockwise tilt in the image turns z towards the
    image's right, +y (about x, negative): hence the minus signs.
    """
    yaw, pitch, roll = (math.radians(-a) for a in (yaw_deg, pitch_deg, roll_deg))
    return _FACING_CAMERA @ _rotation_z(yaw) @ _rotation_y(pitch) @ _rotation_x(roll)


def quaternion(rotation: np.ndarray) -> Tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix, w >= 0."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4
    elif m[0, 0] >= m[1, 1] and m[0, 0] >= m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s
    elif m[1, 1] >= m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = (m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s
    sign = -1.0 if q[3] < 0 else 1.0
    return tuple(float(sign * v) for v in q)


def face_and_gaze_frames(position: Tuple[float, float, float], yaw_deg: float,
                         pitch_deg: float, roll_deg: float) -> Optional[Tuple[Frame, Frame]]:
    """The face and gaze frames, or None when the position or the pose is unknown (NaN):
    REP-155 frames need both."""
    values = (*position, yaw_deg, pitch_deg, roll_deg)
    if not all(math.isfinite(v) for v in values):
        return None
    rotation = face_rotation(yaw_deg, pitch_deg, roll_deg)
    translation = tuple(float(v) for v in position)
    return (Frame(translation, quaternion(rotation)),
            Frame(translation, quaternion(rotation @ _GAZE_IN_FACE)))
