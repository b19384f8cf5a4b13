"""CenterFace: face boxes and 5 landmarks from a heatmap, box sizes and centre offsets.

The model (from deface 1.5.0, MIT) takes RGB in 0..255, any input size that is a multiple
of 32, and answers on a grid 4 times coarser: a face-centre heatmap, log box sizes, centre
offsets and landmark positions relative to the box.
"""

from pathlib import Path

import cv2
import numpy as np
import onnxruntime

from face_detection.core.face_boxes import (FaceBoxes, clip_to_image, non_maximum_suppression,
                                       resize_into)
from face_detection.core.model_files import Signature, dims_match

_STRIDE = 4
_SIZE_MULTIPLE = 32
# CenterFace's own NMS threshold (its reference code and deface), not the confidence one
NMS_IOU = 0.3
# output channels: heatmap, scale (log h, log w), offset (y, x), landmarks (y, x) x 5
_OUTPUT_CHANNELS = (1, 2, 2, 10)


class CenterFaceDetector:

    # the input is the image's own size: a crop costs a fraction of the whole frame
    cost_follows_pixels = True

    def __init__(self, session: onnxruntime.InferenceSession, model_path: Path,
                 confidence_threshold: float, max_input_side: int = 640):
        self.session = session
        self.model_path = model_path
        self.confidence_threshold = confidence_threshold
        # larger images are scaled down to this; smaller ones keep their pixels (a face
        # the detector sees is never blown up)
        self.max_input_side = max_input_side
        self._input_name = session.get_inputs()[0].name
        self._output_names = [tensor.name for tensor in session.get_outputs()]

    @staticmethod
    def accepts(layout: Signature) -> bool:
        inputs, outputs = layout
        return (len(inputs) == 1 and dims_match(next(iter(inputs.values())), [None, 3, None, None])
                and len(outputs) == len(_OUTPUT_CHANNELS)
                and all(dims_match(shape, [None, channels, None, None])
                        for shape, channels in zip(outputs.values(), _OUTPUT_CHANNELS)))

    def input_tensor(self, bgr: np.ndarray, max_scale: float = 1.0):
        """The network input for `bgr` and the scale from image to input pixels (at most
        `max_scale`)."""
        height, width = bgr.shape[:2]
        scale = min(max_scale, self.max_input_side / max(height, width))
        input_h = _round_up(round(height * scale), _SIZE_MULTIPLE)
        input_w = _round_up(round(width * scale), _SIZE_MULTIPLE)
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        if scale < 1.0:
            canvas, scale = resize_into(rgb, input_h, input_w)
        else:
            canvas = np.zeros((input_h, input_w, 3), np.uint8)
            canvas[:height, :width] = rgb
        return canvas.transpose(2, 0, 1)[np.newaxis].astype(np.float32), scale

    def detect(self, bgr: np.ndarray, max_scale: float = 1.0) -> FaceBoxes:
        """The faces in `bgr`, read scaled by at most `max_scale` (below 1: fewer pixels,
        for faces known to be large)."""
        tensor, scale = self.input_tensor(bgr, max_scale)
        heatmap, log_size, offset, landmarks = self.session.run(
            self._output_names, {self._input_name: tensor})
        boxes = decode(heatmap[0], log_size[0], offset[0], landmarks[0],
                       self.confidence_threshold)
        if len(boxes) == 0:
            return boxes
        return FaceBoxes(clip_to_image(boxes.xyxy / scale, bgr.shape), boxes.confidence,
                         boxes.landmarks / scale)


def decode(heatmap: np.ndarray, log_size: np.ndarray, offset: np.ndarray,
           landmarks: np.ndarray, threshold: float) -> FaceBoxes:
    """Faces in network-input pixels from one image's outputs ([C, H/4, W/4] each)."""
    rows, cols = np.nonzero(heatmap[0] >= threshold)
    if len(rows) == 0:
        return FaceBoxes.empty()
    box_h = np.exp(log_size[0, rows, cols]) * _STRIDE
    box_w = np.exp(log_size[1, rows, cols]) * _STRIDE
    centre_y = (rows + offset[0, rows, cols] + 0.5) * _STRIDE
    centre_x = (cols + offset[1, rows, cols] + 0.5) * _STRIDE
    x1, y1 = centre_x - box_w / 2, centre_y - box_h / 2
    xyxy = np.column_stack([x1, y1, x1 + box_w, y1 + box_h]).astype(np.float32)
    scores = heatmap[0, rows, cols].astype(np.float32)
    # landmark channels alternate y, x, relative to the box's top-left corner and size
    points = landmarks[:, rows, cols].T.reshape(-1, 5, 2)[:, :, ::-1]
    points = points * np.stack([box_w, box_h], axis=1)[:, None, :] + np.stack(
        [x1, y1], axis=1)[:, None, :]
    kept = non_maximum_suppression(xyxy, scores, NMS_IOU)
    return FaceBoxes(xyxy[kept], scores[kept], points[kept].astype(np.float32))


def _round_up(value: int, multiple: int) -> int:
    return max(multiple, -(-value // multiple) * multiple)
