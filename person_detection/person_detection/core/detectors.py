"""Object detectors on ONNX Runtime: pre-processing, decoding, class filter, NMS.

Two model layouts, told apart by the file's outputs:
- YOLO (Ultralytics YOLO11 / YOLOv8 export, the deliverable's person_detection_yolov11m.onnx):
  one output [1, 4 + classes, N] of (cx, cy, w, h, class scores), class names in the ONNX
  metadata `names`.
- NanoDet-m (the embedded default, COCO-80): per stride 8/16/32 a score output [1, N, 80]
  (probabilities) and a box-distribution output [1, N, 44] (4 sides x 11 bins, GFL).
Each gets the input it was trained on: YOLO a letterbox (aspect ratio kept, grey padding)
in RGB / 255; NanoDet-m a plain resize (its training used keep_ratio: false; measured on the
bus photo: 4 of 4 people found this way, 2 of 4 letterboxed) in BGR with its mean and std.
Detections below the confidence threshold or outside the target classes are dropped before
NMS, and NMS runs per class with its own IoU threshold.
"""

import ast
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Tuple

import cv2
import numpy as np
import onnxruntime
import supervision as sv

from dec_common.core.onnx_sessions import ModelLoadError, open_session

COCO_CLASSES = (
    'person', 'bicycle', 'car', 'motorcycle', 'airplane', 'bus', 'train', 'truck', 'boat',
    'traffic light', 'fire hydrant', 'stop sign', 'parking meter', 'bench', 'bird', 'cat',
    'dog', 'horse', 'sheep', 'cow', 'elephant', 'bear', 'zebra', 'giraffe', 'backpack',
    'umbrella', 'handbag', 'tie', 'suitcase', 'frisbee', 'skis', 'snowboard', 'sports ball',
    'kite', 'baseball bat', 'baseball glove', 'skateboard', 'surfboard', 'tennis racket',
    'bottle', 'wine glass', 'cup', 'fork', 'knife', 'spoon', 'bowl', 'banana', 'apple',
    'sandwich', 'orange', 'broccoli', 'carrot', 'hot dog', 'pizza', 'donut', 'cake', 'chair',
    'couch', 'potted plant', 'bed', 'dining table', 'toilet', 'tv', 'laptop', 'mouse',
    'remote', 'keyboard', 'cell phone', 'microwave', 'oven', 'toaster', 'sink',
    'refrigerator', 'book', 'clock', 'vase', 'scissors', 'teddy bear', 'hair drier',
    'toothbrush')
LETTERBOX_FILL = 114
NANODET_STRIDES = (8, 16, 32)
NANODET_MEAN_BGR = (103.53, 116.28, 123.675)
NANODET_STD_BGR = (57.375, 57.12, 58.395)
CENTERNET_TOP = [100, 6]
MOVENET_OUTPUT = [6, 56]
# (height, width): multiples of 32 near the 4:3 camera frame; measured in scripts/bench detectors
MOVENET_INPUT = (256, 320)


@dataclass(frozen=True)
class InputTransform:
    """How an image was scaled and padded into the network input, and back."""

    scale_x: float
    scale_y: float
    pad_x: float = 0.0
    pad_y: float = 0.0

    def to_image(self, boxes_xyxy: np.ndarray, width: int, height: int) -> np.ndarray:
        boxes = (boxes_xyxy - [self.pad_x, self.pad_y, self.pad_x, self.pad_y]) / \
            [self.scale_x, self.scale_y, self.scale_x, self.scale_y]
        return np.clip(boxes, 0, [width, height, width, height]).astype(np.float32)


def letterboxed(bgr: np.ndarray, width: int, height: int) -> Tuple[np.ndarray, InputTransform]:
    """`bgr` scaled into a width x height canvas (ratio kept, centred, grey padding)."""
    image_h, image_w = bgr.shape[:2]
    scale = min(width / image_w, height / image_h)
    new_w, new_h = int(round(image_w * scale)), int(round(image_h * scale))
    pad_x, pad_y = (width - new_w) // 2, (height - new_h) // 2
    canvas = np.full((height, width, 3), LETTERBOX_FILL, np.uint8)
    canvas[pad_y:pad_y + new_h, pad_x:pad_x + new_w] = cv2.resize(
        bgr, (new_w, new_h), interpolation=cv2.INTER_LINEAR)
    return canvas, InputTransform(scale, scale, float(pad_x), float(pad_y))


def letterbox(bgr: np.ndarray, width: int, height: int) -> Tuple[np.ndarray, InputTransform]:
    """The network input [1, 3, height, width] (RGB / 255), the image centred, ratio kept."""
    canvas, transform = letterboxed(bgr, width, height)
    return cv2.dnn.blobFromImage(canvas, 1.0 / 255.0, swapRB=True), transform


def resize_normalised(bgr: np.ndarray, width: int, height: int, mean: Sequence[float],
                      std: Sequence[float]) -> Tuple[np.ndarray, InputTransform]:
    """The network input [1, 3, height, width]: the image resized, (BGR - mean) / std."""
    image_h, image_w = bgr.shape[:2]
    resized = cv2.resize(bgr, (width, height), interpolation=cv2.INTER_LINEAR)
    planes = np.empty((1, 3, height, width), np.float32)
    for channel, plane in enumerate(cv2.split(resized)):
        # x / std - mean / std in one pass per plane (half the time of blobFromImage + scale)
        cv2.addWeighted(plane, 1.0 / std[channel], plane, 0.0, -mean[channel] / std[channel],
                        dst=planes[0, channel], dtype=cv2.CV_32F)
    return planes, InputTransform(width / image_w, height / image_h)


def class_ids_for(names: Sequence[str], target_classes: Sequence[str]) -> Optional[np.ndarray]:
    """Indices of `target_classes` in `names`; None for [all]. Unknown names raise ValueError."""
    if list(target_classes) == ['all']:
        return None
    unknown = [c for c in target_classes if c not in names]
    if unknown:
        raise ValueError(f'unknown class name(s) {unknown}; the model knows: {", ".join(names)}')
    return np.array([names.index(c) for c in target_classes], dtype=int)


def kept_by(detections: sv.Detections, confidence_threshold: float,
            class_filter: Optional[np.ndarray]) -> sv.Detections:
    """The detections that `detect` with this threshold and class filter (None: all) would
    keep: for boxes that did not come from it (the tracker's predictions)."""
    keep = np.asarray(detections.confidence, np.float64) >= confidence_threshold
    if class_filter is not None:
        keep &= np.isin(detections.class_id, class_filter)
    return detections[keep]


def nms_per_class(boxes: np.ndarray, scores: np.ndarray, class_ids: np.ndarray,
                  iou_threshold: float) -> np.ndarray:
    """Indices kept by non-maximum suppression applied within each class."""
    if len(boxes) == 0:
        return np.zeros(0, dtype=int)
    # shifting each class into its own region lets one NMS pass keep classes apart
    offset = (boxes.max() + 1.0) * class_ids[:, None].astype(np.float32)
    shifted = boxes + offset
    xywh = np.column_stack([shifted[:, :2], shifted[:, 2:] - shifted[:, :2]])
    kept = cv2.dnn.NMSBoxes(xywh.tolist(), scores.tolist(), 0.0, iou_threshold)
    return np.array(kept, dtype=int).reshape(-1)


def _rows_reaching(scores: np.ndarray, threshold: float) -> np.ndarray:
    """Indices of the rows of `scores` [N, classes] with a score >= threshold, ascending.

    One comparison over all scores, much faster than a per-row max (numpy reduces short
    rows slowly: 0.27 ms against 0.04 ms for NanoDet's 2704 x 80)."""
    return np.unique(np.flatnonzero(scores.ravel() >= threshold) // scores.shape[1])


class Detector:
    """Base: one ONNX session, letterboxed input, typed sv.Detections out."""

    channels_last = False   # NCHW input; NHWC (TF) models say True

    def __init__(self, session: onnxruntime.InferenceSession, class_names: Sequence[str],
                 input_size: Optional[Tuple[int, int]] = None):
        """`input_size` (height, width) for a model whose input size is not fixed."""
        self.session = session
        self.class_names = tuple(class_names)
        self.last_inference_s = 0.0   # session.run of the last detect(), for /diagnostics
        model_input = session.get_inputs()[0]
        self.input_name = model_input.name
        self.input_type = np.int32 if model_input.type == 'tensor(int32)' else np.float32
        spatial = model_input.shape[1:3] if self.channels_last else model_input.shape[2:4]
        self.input_height, self.input_width = input_size or (int(spatial[0]), int(spatial[1]))

    def warm_up(self) -> None:
        """One pass over a zero image, so the first camera frame is not slow."""
        size = (self.input_height, self.input_width)
        shape = (1, *size, 3) if self.channels_last else (1, 3, *size)
        self.session.run(None, {self.input_name: np.zeros(shape, self.input_type)})

    def detect(self, bgr: np.ndarray, confidence_threshold: float,
               class_filter: Optional[np.ndarray], iou_threshold: float) -> sv.Detections:
        tensor, transform = self.prepare(bgr)
        started = time.perf_counter()
        outputs = self.session.run(None, {self.input_name: tensor})
        self.last_inference_s = time.perf_counter() - started
        boxes, scores, class_ids = self._decode(outputs, confidence_threshold)
        if class_filter is not None:
            keep = np.isin(class_ids, class_filter)
            boxes, scores, class_ids = boxes[keep], scores[keep], class_ids[keep]
        kept = nms_per_class(boxes, scores, class_ids, iou_threshold)
        image_h, image_w = bgr.shape[:2]
        return sv.Detections(xyxy=transform.to_image(boxes[kept], image_w, image_h).reshape(-1, 4),
                             confidence=scores[kept].astype(np.float32),
                             class_id=class_ids[kept].astype(int))

    def prepare(self, bgr: np.ndarray) -> Tuple[np.ndarray, InputTransform]:
        """The network input for `bgr`, and how to map boxes back."""
        raise NotImplementedError

    def _decode(self, outputs, threshold: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(boxes xyxy in network-input pixels, best score, its class) of the candidates
        whose best score reaches `threshold`."""
        raise NotImplementedError


class YoloDetector(Detector):
    """Ultralytics YOLO11 / YOLOv8 ONNX export: [1, 4 + classes, N]."""

    def prepare(self, bgr):
        return letterbox(bgr, self.input_width, self.input_height)

    def _decode(self, outputs, threshold):
        predictions = outputs[0][0]                       # [4 + classes, N]
        # along the contiguous axis: a fast reduction, unlike NanoDet's rows below
        candidates = predictions[:, (predictions[4:] >= threshold).any(axis=0)]
        class_ids = candidates[4:].argmax(axis=0)
        centre, size = candidates[:2].T, candidates[2:4].T
        return (np.hstack([centre - size / 2, centre + size / 2]),
                candidates[4 + class_ids, np.arange(candidates.shape[1])], class_ids)


class NanoDetDetector(Detector):
    """NanoDet-m: per stride, class probabilities [1, N, 80] and GFL distances [1, N, 44]."""

    def __init__(self, session, class_names):
        super().__init__(session, class_names)
        self._grids = {}
        for stride in NANODET_STRIDES:
            cells_x, cells_y = self.input_width // stride, self.input_height // stride
            ys, xs = np.mgrid[0:cells_y, 0:cells_x]
            centres = (np.stack([xs.ravel(), ys.ravel()], axis=1) + 0.5) * stride
            self._grids[cells_x * cells_y] = (stride, centres.astype(np.float32))

    def prepare(self, bgr):
        return resize_normalised(bgr, self.input_width, self.input_height, NANODET_MEAN_BGR,
                                 NANODET_STD_BGR)

    def _decode(self, outputs, threshold):
        by_shape = {}
        for output in outputs:
            by_shape.setdefault(output.shape[1], []).append(output[0])
        boxes, scores, class_ids = [], [], []
        for cells, (stride, centres) in self._grids.items():
            score_map, distribution = sorted(by_shape[cells],
                                             key=lambda a: a.shape[1] != len(self.class_names))
            keep = _rows_reaching(score_map, threshold)  # the rest is decoded only here
            ids = score_map[keep].argmax(axis=1)
            best = score_map[keep, ids]
            bins = distribution[keep].reshape(-1, 4, distribution.shape[1] // 4)
            weights = np.exp(bins - bins.max(axis=2, keepdims=True))
            weights /= weights.sum(axis=2, keepdims=True)
            distances = (weights * np.arange(bins.shape[2])).sum(axis=2) * stride  # l t r b
            kept_centres = centres[keep]
            boxes.append(np.hstack([kept_centres - distances[:, :2],
                                    kept_centres + distances[:, 2:]]))
            class_ids.append(ids)
            scores.append(best)
        return np.vstack(boxes), np.concatenate(scores), np.concatenate(class_ids)


class CenterNetDetector(Detector):
    """CenterNet-MobileNetV3 (TF.js, COCO-80): NHWC RGB 0-255 in; among its outputs the
    decoded top 100 [1, 100, 6] of (x1, y1, x2, y2 in input pixels, score, class)."""

    channels_last = True

    def prepare(self, bgr):
        image_h, image_w = bgr.shape[:2]
        resized = cv2.resize(bgr, (self.input_width, self.input_height),
                             interpolation=cv2.INTER_LINEAR)
        tensor = resized[None, :, :, ::-1].astype(np.float32)
        return tensor, InputTransform(self.input_width / image_w, self.input_height / image_h)

    def _decode(self, outputs, threshold):
        top = next(o[0] for o in outputs if o.ndim == 3 and o.shape[2] == 6)
        kept = top[top[:, 4] >= threshold]
        return kept[:, :4], kept[:, 4], kept[:, 5].astype(int)


class MoveNetMultiPoseDetector(Detector):
    """MoveNet MultiPose (TF.js, people only): NHWC RGB int32 0-255 of any size that is a
    multiple of 32 in; [1, 6, 56] out, per person 17 keypoints (y, x, score) then the box
    (ymin, xmin, ymax, xmax, score), normalised to the input."""

    channels_last = True

    def prepare(self, bgr):
        canvas, transform = letterboxed(bgr, self.input_width, self.input_height)
        return canvas[None, :, :, ::-1].astype(np.int32), transform

    def _decode(self, outputs, threshold):
        people = outputs[0][0]
        kept = people[people[:, 55] >= threshold]
        scale = np.array([self.input_width, self.input_height] * 2, np.float32)
        return (kept[:, [52, 51, 54, 53]] * scale, kept[:, 55],
                np.zeros(len(kept), dtype=int))


def load_detector(path: Path, threads: int = 0, device: str = 'cpu',
                  allow_fallback: bool = True) -> Detector:
    """The detector for the model file at `path` on `device`, chosen by its output layout."""
    session = open_session(path, threads, device, allow_fallback)
    outputs = session.get_outputs()
    if len(outputs) == 1 and outputs[0].shape[1:] == MOVENET_OUTPUT:
        return MoveNetMultiPoseDetector(session, ('person',), MOVENET_INPUT)
    if any(o.shape[1:] == CENTERNET_TOP for o in outputs):
        return CenterNetDetector(session, COCO_CLASSES)
    if len(outputs) == 1 and len(outputs[0].shape) == 3:
        names = session.get_modelmeta().custom_metadata_map.get('names')
        if names is None:
            raise ModelLoadError(f'{path}: a YOLO-layout model without class names in its '
                             f'metadata (names); export it with Ultralytics')
        class_map = ast.literal_eval(names)
        return YoloDetector(session, [class_map[i] for i in sorted(class_map)])
    if len(outputs) == 2 * len(NANODET_STRIDES):
        return NanoDetDetector(session, COCO_CLASSES)
    raise ModelLoadError(f'{path}: unknown detector layout (outputs '
                     f'{[(o.name, o.shape) for o in outputs]}); expected an Ultralytics YOLO '
                     f'export or NanoDet-m')
