"""The face detectors' common result, and the box arithmetic they share."""

from dataclasses import dataclass
from typing import Optional, Tuple

import cv2
import numpy as np


@dataclass(frozen=True)
class FaceBoxes:
    """Faces found in one image, parallel arrays sorted by falling confidence."""

    # [N, 4] x1, y1, x2, y2 in pixels of the image given to detect()
    xyxy: np.ndarray
    # [N] 0..1
    confidence: np.ndarray
    # [N, 5, 2] x, y of the right eye, left eye, nose tip, right and left mouth corner
    # (the person's right and left), or None when the detector gives no landmarks
    landmarks: Optional[np.ndarray] = None

    def __len__(self) -> int:
        return len(self.confidence)

    def take(self, indices) -> 'FaceBoxes':
        """The faces at `indices` (a sequence or an array of positions), in that order."""
        return FaceBoxes(self.xyxy[indices], self.confidence[indices],
                         None if self.landmarks is None else self.landmarks[indices])

    @staticmethod
    def empty() -> 'FaceBoxes':
        return FaceBoxes(np.zeros((0, 4), np.float32), np.zeros(0, np.float32))


def resize_into(image: np.ndarray, height: int, width: int,
                pad_value: int = 0) -> Tuple[np.ndarray, float]:
    """`image` scaled to fit (height, width) keeping its aspect ratio, padded right and below.

    Returns the canvas and the scale, so that image pixels = canvas pixels / scale.
    """
    scale = min(height / image.shape[0], width / image.shape[1])
    fitted_h = min(height, round(image.shape[0] * scale))
    fitted_w = min(width, round(image.shape[1] * scale))
    canvas = np.full((height, width) + image.shape[2:], pad_value, image.dtype)
    canvas[:fitted_h, :fitted_w] = cv2.resize(image, (fitted_w, fitted_h),
                                              interpolation=cv2.INTER_LINEAR)
    return canvas, scale


def clip_to_image(xyxy: np.ndarray, image_shape: Tuple[int, ...]) -> np.ndarray:
    """Boxes limited to the image, so a face cut by the border keeps its visible part."""
    height, width = image_shape[:2]
    return np.clip(xyxy, 0.0, [width, height, width, height]).astype(np.float32)


def non_maximum_suppression(xyxy: np.ndarray, scores: np.ndarray,
                            iou_threshold: float) -> np.ndarray:
    """Indices of the boxes kept, by falling score."""
    if len(scores) == 0:
        return np.zeros(0, np.int64)
    xywh = np.column_stack([xyxy[:, :2], xyxy[:, 2:] - xyxy[:, :2]])
    kept = cv2.dnn.NMSBoxes(xywh.tolist(), scores.tolist(), 0.0, iou_threshold)
    kept = np.asarray(kept, np.int64).reshape(-1)
    return kept[np.argsort(-scores[kept], kind='stable')]


def areas(xyxy: np.ndarray) -> np.ndarray:
    return (np.clip(xyxy[:, 2] - xyxy[:, 0], 0, None)
            * np.clip(xyxy[:, 3] - xyxy[:, 1], 0, None)).astype(np.float64)


def intersections(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """[len(first), len(second)] intersection areas of xyxy boxes."""
    a, b = first[:, None, :].astype(np.float64), second[None, :, :].astype(np.float64)
    width = np.minimum(a[..., 2], b[..., 2]) - np.maximum(a[..., 0], b[..., 0])
    height = np.minimum(a[..., 3], b[..., 3]) - np.maximum(a[..., 1], b[..., 1])
    return np.clip(width, 0, None) * np.clip(height, 0, None)


def iou_matrix(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """[len(first), len(second)] intersection over union of xyxy boxes."""
    intersection = intersections(first, second)
    union = areas(first)[:, None] + areas(second)[None, :] - intersection
    return intersection / np.maximum(union, 1e-9)
