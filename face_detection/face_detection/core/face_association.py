"""Which person track each face belongs to: the Hungarian algorithm on box geometry.

The spec names IoU, but a face is a small part of its person's box, so their IoU is tiny
and would lose to a neighbour's. What marks a face as a person's is that it lies inside the
top part of that person's box: the match score is the share of the face box inside the
person box (intersection over face area), allowed only when the face centre is within the
person box's width and its top TOP_SHARE of height. Where people overlap and a face lies in
both boxes, the person whose centre line the face is nearer wins.
"""

from typing import List, Optional

import numpy as np
from scipy.optimize import linear_sum_assignment

from face_detection.core.face_boxes import areas, intersections

# a face belongs to the upper part of its person's box (standing or seated, cut off below)
TOP_SHARE = 0.5
# at least this share of the face box inside the person box
MIN_FACE_INSIDE = 0.5
# cost of a face centre's horizontal offset from the person's centre line, per box width:
# small, so that it only decides between boxes that hold the face equally
CENTRING_WEIGHT = 0.5
_NO_MATCH = 1e6


def match_cost(faces_xyxy: np.ndarray, persons_xyxy: np.ndarray) -> np.ndarray:
    """[faces, persons] cost: 1 - share of the face inside + centring; _NO_MATCH when gated."""
    inside = intersections(faces_xyxy, persons_xyxy) / np.maximum(areas(faces_xyxy), 1e-9)[:, None]
    centre_x = ((faces_xyxy[:, 0] + faces_xyxy[:, 2]) / 2)[:, None]
    centre_y = ((faces_xyxy[:, 1] + faces_xyxy[:, 3]) / 2)[:, None]
    left, top, right, bottom = (persons_xyxy[None, :, column] for column in range(4))
    allowed = ((inside >= MIN_FACE_INSIDE) & (centre_x >= left) & (centre_x <= right)
               & (centre_y >= top) & (centre_y <= top + TOP_SHARE * (bottom - top)))
    offset = np.abs(centre_x - (left + right) / 2) / np.maximum(right - left, 1e-9)
    return np.where(allowed, 1.0 - inside + CENTRING_WEIGHT * offset, _NO_MATCH)


def associate(faces_xyxy: np.ndarray, persons_xyxy: np.ndarray) -> List[Optional[int]]:
    """For each face, the index of its person box, or None; each person gets one face."""
    matches: List[Optional[int]] = [None] * len(faces_xyxy)
    if len(faces_xyxy) == 0 or len(persons_xyxy) == 0:
        return matches
    cost = match_cost(np.asarray(faces_xyxy, np.float64), np.asarray(persons_xyxy, np.float64))
    for face, person in zip(*linear_sum_assignment(cost)):
        if cost[face, person] < _NO_MATCH:
            matches[face] = int(person)
    return matches
