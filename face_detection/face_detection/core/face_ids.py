"""Ids of the face node's own, for faces that no person track claims.

They start above OWN_ID_BASE, out of the way of person track ids (BYTETrack counts from 1),
and a face keeps its id from one processed frame to the next while its box overlaps its
previous box by MIN_IOU. This is continuity, not tracking: a face missed for one frame comes
back with a new id.
"""

from typing import List

import numpy as np
from scipy.optimize import linear_sum_assignment

from face_detection.core.face_boxes import iou_matrix

OWN_ID_BASE = 1_000_000
MIN_IOU = 0.3


class OwnFaceIds:

    def __init__(self):
        self._next_id = OWN_ID_BASE + 1
        self._previous_xyxy = np.zeros((0, 4))
        self._previous_ids: List[str] = []

    def assign(self, xyxy: np.ndarray) -> List[str]:
        """Ids for this frame's unclaimed faces (boxes [N, 4]), in order."""
        ids = [''] * len(xyxy)
        if len(xyxy) and len(self._previous_ids):
            overlap = iou_matrix(xyxy, self._previous_xyxy)
            for face, previous in zip(*linear_sum_assignment(-overlap)):
                if overlap[face, previous] >= MIN_IOU:
                    ids[face] = self._previous_ids[previous]
        for face, face_id in enumerate(ids):
            if not face_id:
                ids[face] = str(self._next_id)
                self._next_id += 1
        self._previous_xyxy, self._previous_ids = np.asarray(xyxy, np.float64), ids
        return ids
