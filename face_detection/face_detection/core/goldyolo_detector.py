"""GoldYOLO head detector: the deliverable's `face_detection_goldYOLO.onnx`.

A PINTO model zoo export with its post-processing (NMS included) inside the graph: input
[1, 3, 480, 640] RGB in 0..1, output one row per head, [batch, class, x1, y1, x2, y2, score]
in input pixels. The image is letterboxed into the input (scaled keeping its aspect ratio,
padded right and below), which for the 640x480 cameras is a plain copy.
"""

from pathlib import Path

import cv2
import numpy as np
import onnxruntime

from face_detection.core.face_boxes import FaceBoxes, clip_to_image, resize_into
from face_detection.core.model_files import Signature, dims_match

_ROW_LENGTH = 7
_BOX_COLUMNS = slice(2, 6)
_SCORE_COLUMN = 6
# YOLO's letterbox grey
_PAD_VALUE = 114


class GoldYoloDetector:

    # every image is scaled into the fixed input: a crop costs as much as the whole frame
    cost_follows_pixels = False

    def __init__(self, session: onnxruntime.InferenceSession, model_path: Path,
                 confidence_threshold: float):
        self.session = session
        self.model_path = model_path
        self.confidence_threshold = confidence_threshold
        model_input = session.get_inputs()[0]
        self._input_name = model_input.name
        self._input_h, self._input_w = model_input.shape[2:]

    @staticmethod
    def accepts(layout: Signature) -> bool:
        inputs, outputs = layout
        if len(inputs) != 1 or len(outputs) != 1:
            return False
        input_shape = next(iter(inputs.values()))
        return (dims_match(input_shape, [1, 3, None, None])
                and all(isinstance(dim, int) for dim in input_shape)
                and dims_match(next(iter(outputs.values())), [None, _ROW_LENGTH]))

    def input_tensor(self, bgr: np.ndarray):
        """The network input for `bgr` and the scale from image to input pixels."""
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        canvas, scale = resize_into(rgb, self._input_h, self._input_w, _PAD_VALUE)
        return (canvas.transpose(2, 0, 1)[np.newaxis].astype(np.float32) / 255.0), scale

    def detect(self, bgr: np.ndarray) -> FaceBoxes:
        tensor, scale = self.input_tensor(bgr)
        rows = self.session.run(None, {self._input_name: tensor})[0].reshape(-1, _ROW_LENGTH)
        rows = rows[rows[:, _SCORE_COLUMN] >= self.confidence_threshold]
        rows = rows[np.argsort(-rows[:, _SCORE_COLUMN], kind='stable')]
        return FaceBoxes(clip_to_image(rows[:, _BOX_COLUMNS] / scale, bgr.shape),
                         rows[:, _SCORE_COLUMN].astype(np.float32))
