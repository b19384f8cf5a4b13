"""The verbose-mode debug image: face boxes, ids, head-pose axes and the mutual gaze flag."""

import math
from typing import Sequence

import cv2
import numpy as np

from face_detection.core.face_pipeline import Face
from face_detection.core.head_pose import axes_from_pose

GAZE_COLOUR = (0, 200, 0)        # BGR
NO_GAZE_COLOUR = (0, 140, 255)
# head axes as 6DRepNet draws them: toward the left ear red, chin green, nose blue
AXIS_COLOURS = ((0, 0, 255), (0, 255, 0), (255, 0, 0))


def annotate(bgr: np.ndarray, faces: Sequence[Face]) -> np.ndarray:
    image = bgr.copy()
    for face in faces:
        colour = GAZE_COLOUR if face.mutual_gaze else NO_GAZE_COLOUR
        x1, y1, x2, y2 = (int(round(value)) for value in face.xyxy)
        cv2.rectangle(image, (x1, y1), (x2, y2), colour, 2)
        owner = f' person {face.person_id}' if face.person_id else ''
        _label(image, f'face {face.face_id}{owner}', (x1, y1 - 22), colour)
        if math.isnan(face.pose.yaw):
            _label(image, 'pose unknown', (x1, y1 - 6), colour)
            continue
        gaze = 'GAZE' if face.mutual_gaze else 'no gaze'
        _label(image, f'{gaze} y{face.pose.yaw:+.0f} p{face.pose.pitch:+.0f} '
                      f'r{face.pose.roll:+.0f}', (x1, y1 - 6), colour)
        _draw_axes(image, face, length=0.6 * max(x2 - x1, y2 - y1))
    return image


def _draw_axes(image: np.ndarray, face: Face, length: float) -> None:
    axes = axes_from_pose(face.pose)
    # the nose points opposite the head's back axis
    directions = (axes[:, 0], axes[:, 1], -axes[:, 2])
    centre_x, centre_y = face.centre
    origin = (int(round(centre_x)), int(round(centre_y)))
    for direction, colour in zip(directions, AXIS_COLOURS):
        tip = (int(round(centre_x + length * direction[0])),
               int(round(centre_y + length * direction[1])))
        cv2.line(image, origin, tip, colour, 2)


def _label(image: np.ndarray, text: str, origin, colour) -> None:
    x, y = origin[0], max(origin[1], 12)
    cv2.putText(image, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(image, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv2.LINE_AA)
