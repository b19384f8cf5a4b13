"""BYTETrack (Zhang et al., ECCV 2022) over the detections of each frame.

Every detection that reaches the tracker (from confidenceThreshold up) is used:
  1. detections from `track_threshold` up are matched to the confirmed tracks, those in view
     and those lost (Hungarian assignment on IoU x confidence; a pair needs IoU >= match_iou);
  2. the weaker ones are matched to the confirmed tracks still in view and unmatched (IoU >=
     0.5, BYTETrack's value), which keeps a track through blurred or half-hidden frames, but
     only when the box keeps the size the track had at its last confident match: a sliver of
     a hidden person (his legs beside the one in front) would otherwise pull the track into a
     small box that no longer matches him when he reappears;
  3. the confident detections left over are matched to the tentative tracks, and start new
     ones, except those lying mostly inside a stronger box of their class (NanoDet-m also
     reports parts of a person: a head, one side). A tentative track gets its id once it
     has been matched in `confirmation_frames` consecutive frames; missing one frame ends
     it, so a single-frame false positive never becomes a track. Tracks born in the first
     frame are confirmed at once (BYTETrack's own rule): whoever is in view when the node
     starts has an id from its first answer.
Confirmed tracks left unmatched are lost: kept, moving on their predicted course, for
track_buffer x frame_rate / 30 frames (BYTETrack's convention: the buffer is counted at 30 fps).
A detection is published with its track's id only in the frames it was matched in.

On a camera frame the detector skips (`predict`), every track moves on its course by one frame
and the tracks matched at the last detected frame are given at their predicted boxes. Frames
are camera frames throughout (the motion model, the lost-track buffer); the rules above that
speak of the previous frame or consecutive frames mean frames the detector ran on.
"""

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np
import supervision as sv
from scipy.optimize import linear_sum_assignment

SECOND_MATCH_IOU = 0.5
# a weak box may differ from the track's confident size by this factor in width and height
WEAK_BOX_SIZE_RATIO = 0.7
# a confident box this much inside a stronger one starts no track of its own
PART_OF_ANOTHER_SHARE = 0.8


class _BoxKalman:
    """BYTETrack's constant-velocity Kalman filter over (centre x, centre y, width / height,
    height), its noise scaled by the box height."""

    _POSITION_WEIGHT = 1.0 / 20
    _VELOCITY_WEIGHT = 1.0 / 160
    _MOTION = np.eye(8) + np.eye(8, k=4)
    _OBSERVE = np.eye(4, 8)

    def __init__(self, xyah: np.ndarray):
        height = xyah[3]
        self.mean = np.r_[xyah, np.zeros(4)]
        std = np.array([2 * self._POSITION_WEIGHT * height, 2 * self._POSITION_WEIGHT * height,
                        1e-2, 2 * self._POSITION_WEIGHT * height,
                        10 * self._VELOCITY_WEIGHT * height, 10 * self._VELOCITY_WEIGHT * height,
                        1e-5, 10 * self._VELOCITY_WEIGHT * height])
        self.covariance = np.diag(np.square(std))

    def predict(self, hold_height: bool) -> None:
        if hold_height:                      # a lost track keeps its size (BYTETrack)
            self.mean[7] = 0.0
        height = self.mean[3]
        std = np.array([self._POSITION_WEIGHT * height, self._POSITION_WEIGHT * height, 1e-2,
                        self._POSITION_WEIGHT * height, self._VELOCITY_WEIGHT * height,
                        self._VELOCITY_WEIGHT * height, 1e-5, self._VELOCITY_WEIGHT * height])
        self.mean = self._MOTION @ self.mean
        self.covariance = (self._MOTION @ self.covariance @ self._MOTION.T
                           + np.diag(np.square(std)))

    def update(self, xyah: np.ndarray) -> None:
        height = self.mean[3]
        std = np.array([self._POSITION_WEIGHT * height, self._POSITION_WEIGHT * height, 1e-1,
                        self._POSITION_WEIGHT * height])
        innovation_cov = (self._OBSERVE @ self.covariance @ self._OBSERVE.T
                          + np.diag(np.square(std)))
        gain = np.linalg.solve(innovation_cov, self._OBSERVE @ self.covariance).T
        self.mean = self.mean + gain @ (xyah - self._OBSERVE @ self.mean)
        self.covariance = self.covariance - gain @ innovation_cov @ gain.T

    @property
    def xyxy(self) -> np.ndarray:
        x, y, aspect, height = self.mean[:4]
        width = aspect * height
        return np.array([x - width / 2, y - height / 2, x + width / 2, y + height / 2])


def _xyah(box: np.ndarray) -> np.ndarray:
    width, height = box[2] - box[0], box[3] - box[1]
    return np.array([(box[0] + box[2]) / 2, (box[1] + box[3]) / 2, width / height, height])


def _size(box: np.ndarray) -> np.ndarray:
    return np.array([box[2] - box[0], box[3] - box[1]])


@dataclass
class _Track:
    kalman: _BoxKalman
    class_id: int
    confident_size: np.ndarray      # width, height at the last match from track_threshold up
    last_matched: int               # frame number
    confidence: float               # of the last matched detection
    hits: int = 1                   # consecutive matched frames while tentative
    track_id: Optional[int] = None  # given at confirmation

    @property
    def confirmed(self) -> bool:
        return self.track_id is not None


def _iou(tracks: List[_Track], boxes: np.ndarray, classes: np.ndarray) -> np.ndarray:
    """IoU of each track's predicted box with each detection box, 0 across classes."""
    if not tracks or len(boxes) == 0:
        return np.zeros((len(tracks), len(boxes)))
    predicted = np.array([t.kalman.xyxy for t in tracks])
    top_left = np.maximum(predicted[:, None, :2], boxes[None, :, :2])
    bottom_right = np.minimum(predicted[:, None, 2:], boxes[None, :, 2:])
    overlap = np.prod(np.clip(bottom_right - top_left, 0, None), axis=2)
    areas_t = np.prod(predicted[:, 2:] - predicted[:, :2], axis=1)
    areas_d = np.prod(boxes[:, 2:] - boxes[:, :2], axis=1)
    iou = overlap / (areas_t[:, None] + areas_d[None, :] - overlap + 1e-9)
    same_class = np.array([t.class_id for t in tracks])[:, None] == classes[None, :]
    return iou * same_class


def _inside_a_stronger_box(index: int, boxes: np.ndarray, scores: np.ndarray,
                           classes: np.ndarray, others: List[int]) -> bool:
    """Whether most of box `index` lies inside a higher-scoring box of its class: a part of
    that person (head, shoulders, one side) detected on its own."""
    box = boxes[index]
    area = np.prod(box[2:] - box[:2])
    for other in others:
        if other == index or scores[other] <= scores[index] or classes[other] != classes[index]:
            continue
        overlap = np.prod(np.clip(np.minimum(box[2:], boxes[other, 2:]) -
                                  np.maximum(box[:2], boxes[other, :2]), 0, None))
        if overlap >= PART_OF_ANOTHER_SHARE * area:
            return True
    return False


def _assign(similarity: np.ndarray, allowed: np.ndarray) -> List[Tuple[int, int]]:
    """(row, column) pairs maximising the total similarity over the allowed pairs."""
    if not allowed.any():
        return []
    cost = np.where(allowed, 1.0 - similarity, 2.0)
    rows, columns = linear_sum_assignment(cost)
    return [(r, c) for r, c in zip(rows, columns) if allowed[r, c]]


class PersonTracker:
    """Gives each detection a persistent track id; detections without one are dropped.

    Updated on every processed frame, empty ones included, so tracks age and end.
    """

    def __init__(self, track_threshold: float, track_buffer: int, match_iou: float,
                 frame_rate: int, confirmation_frames: int):
        self._track_threshold = track_threshold
        self._match_iou = match_iou
        self._max_lost_frames = max(1, int(frame_rate / 30.0 * track_buffer))
        self._confirmation_frames = confirmation_frames
        self._tracks: List[_Track] = []
        self._frame = 0                 # camera frames, detected or predicted
        self._last_detected = 0         # the last frame the detector ran on
        self._next_id = 1

    def update(self, detections: sv.Detections) -> sv.Detections:
        self._frame += 1
        boxes = np.asarray(detections.xyxy, np.float64).reshape(-1, 4)
        scores = np.asarray(detections.confidence, np.float64).reshape(-1)
        classes = (np.asarray(detections.class_id) if detections.class_id is not None
                   else np.zeros(len(boxes), int))
        usable = np.all(np.isfinite(boxes), axis=1) & (boxes[:, 2] > boxes[:, 0]) & \
            (boxes[:, 3] > boxes[:, 1]) & np.isfinite(scores)
        self._move_tracks()
        confident = [i for i in np.flatnonzero(usable) if scores[i] >= self._track_threshold]
        stronger_candidates = list(confident)
        weak = [i for i in np.flatnonzero(usable) if scores[i] < self._track_threshold]
        matched_ids = np.full(len(boxes), -1, int)

        confirmed = [t for t in self._tracks if t.confirmed]
        left_confirmed, confident = self._match(confirmed, confident, boxes, scores, classes,
                                                matched_ids, weak_stage=False)
        recent = [t for t in left_confirmed if t.last_matched == self._last_detected]
        self._match(recent, weak, boxes, scores, classes, matched_ids, weak_stage=True)

        tentative = [t for t in self._tracks if not t.confirmed]
        left_tentative, confident = self._match(tentative, confident, boxes, scores, classes,
                                                matched_ids, weak_stage=False)
        for index in confident:
            if _inside_a_stronger_box(index, boxes, scores, classes, stronger_candidates):
                continue
            self._tracks.append(_Track(_BoxKalman(_xyah(boxes[index])), int(classes[index]),
                                       _size(boxes[index]), self._frame,
                                       float(scores[index])))
            self._confirm(self._tracks[-1], index, matched_ids)
        ended = {id(t) for t in left_tentative}
        self._tracks = [t for t in self._tracks if id(t) not in ended]
        self._drop_expired()
        self._last_detected = self._frame
        tracked = detections[matched_ids >= 0]
        tracked.tracker_id = matched_ids[matched_ids >= 0]
        return tracked

    def predict(self, frame_size: Tuple[int, int]) -> sv.Detections:
        """A frame the detector skipped: the tracks matched at the last detected frame, at
        their predicted boxes clipped to the (width, height) frame, with that match's
        confidence. Boxes that leave the frame are not given."""
        self._frame += 1
        self._move_tracks()
        self._drop_expired()
        shown = [t for t in self._tracks if t.confirmed and t.last_matched == self._last_detected]
        xyxy = np.clip(np.array([t.kalman.xyxy for t in shown]).reshape(-1, 4), 0,
                       [*frame_size, *frame_size])
        inside = (xyxy[:, 2] > xyxy[:, 0]) & (xyxy[:, 3] > xyxy[:, 1])
        shown = [t for t, keep in zip(shown, inside) if keep]
        return sv.Detections(xyxy=xyxy[inside].astype(np.float32),
                             confidence=np.array([t.confidence for t in shown], np.float32),
                             class_id=np.array([t.class_id for t in shown], int),
                             tracker_id=np.array([t.track_id for t in shown], int))

    def _drop_expired(self) -> None:
        self._tracks = [t for t in self._tracks
                        if self._frame - t.last_matched <= self._max_lost_frames]

    def _move_tracks(self) -> None:
        """Every track one frame on along its course; a lost one keeps its size (BYTETrack)."""
        for track in self._tracks:
            track.kalman.predict(hold_height=track.last_matched < self._last_detected)

    def _match(self, tracks, candidates, boxes, scores, classes, matched_ids, weak_stage):
        """Matches `tracks` with the detections `candidates` (indices), updates the matched
        tracks; returns the tracks and the candidates left unmatched."""
        iou = _iou(tracks, boxes[candidates], classes[candidates])
        if weak_stage:
            similarity = iou
            allowed = iou >= SECOND_MATCH_IOU
            sizes = boxes[candidates, 2:] - boxes[candidates, :2]
            for row, track in enumerate(tracks):
                ratio = sizes / track.confident_size
                allowed[row] &= np.all((ratio >= WEAK_BOX_SIZE_RATIO) &
                                       (ratio <= 1.0 / WEAK_BOX_SIZE_RATIO), axis=1)
        else:
            similarity = iou * scores[candidates][None, :]
            allowed = (iou >= self._match_iou) & (iou > 0)   # even at matchThreshold 0
        pairs = _assign(similarity, allowed)
        for row, column in pairs:
            track, index = tracks[row], candidates[column]
            track.kalman.update(_xyah(boxes[index]))
            track.confidence = float(scores[index])
            if not weak_stage:
                track.confident_size = _size(boxes[index])
            if track.confirmed:
                matched_ids[index] = track.track_id
            else:
                track.hits += 1
                self._confirm(track, index, matched_ids)
            track.last_matched = self._frame
        matched_rows = {r for r, _ in pairs}
        matched_columns = {c for _, c in pairs}
        return ([t for r, t in enumerate(tracks) if r not in matched_rows],
                [i for c, i in enumerate(candidates) if c not in matched_columns])

    def _confirm(self, track: _Track, index: int, matched_ids: np.ndarray) -> None:
        if track.hits >= self._confirmation_frames or self._frame == 1:
            track.track_id = self._next_id
            self._next_id += 1
            matched_ids[index] = track.track_id
