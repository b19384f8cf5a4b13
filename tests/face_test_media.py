"""Test media for the face tests: photos from installed packages, turned views of them, and
small ONNX graphs with the deliverable face models' exact signatures.

The photos are public domain or CC0 and are loaded from scikit-image and matplotlib, never
stored in the repository. GoldYOLO and SixDRepNet360 cannot be obtained here, so their code
paths run on stand-in graphs built with the `onnx` package: the same input and output names,
shapes and layouts, with outputs computed from the input so that a test can see what the
pre-processing fed them.
"""

from pathlib import Path

import cv2
import matplotlib.cbook
import numpy as np
import onnx
import skimage.data
from onnx import TensorProto, helper

WORKSPACE = Path(__file__).resolve().parents[1]
MODELS = WORKSPACE / 'face_detection' / 'models'
CENTERFACE = MODELS / 'face_detection_centerface.onnx'
FACE_MESH = MODELS / 'face_detection_face_mesh.onnx'


def astronaut() -> np.ndarray:
    """One person, frontal face (BGR, 512 x 512)."""
    return np.ascontiguousarray(skimage.data.astronaut()[:, :, ::-1])


def grace_hopper() -> np.ndarray:
    """Frontal portrait (BGR, 600 x 512)."""
    return cv2.imread(matplotlib.cbook.get_sample_data('grace_hopper.jpg', asfileobj=False))


def cameraman() -> np.ndarray:
    """A man in profile looking toward the image's right (BGR, 512 x 512)."""
    return cv2.cvtColor(skimage.data.camera(), cv2.COLOR_GRAY2BGR)


def mirrored(image: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(image[:, ::-1])


def rotated(image: np.ndarray, degrees: float, centre) -> np.ndarray:
    """`image` turned counter-clockwise on screen by `degrees` about `centre` (x, y)."""
    turn = cv2.getRotationMatrix2D(tuple(float(c) for c in centre), degrees, 1.0)
    return cv2.warpAffine(image, turn, (image.shape[1], image.shape[0]),
                          borderMode=cv2.BORDER_REFLECT)


def lfw_mosaic(faces: bool, first: int, count: int = 50, upscale: int = 2,
               gap: int = 20) -> np.ndarray:
    """Labelled Faces in the Wild 25 x 25 crops (faces 0-99, non-faces 100-199), `upscale`d
    and laid out 10 to a row with `gap` pixels of grey between them (BGR)."""
    patches = skimage.data.lfw_subset()[(0 if faces else 100) + first:][:count]
    cell = 25 * upscale + gap
    rows = -(-count // 10)
    canvas = np.full((rows * cell + gap, 10 * cell + gap), 0.5)
    for index, patch in enumerate(patches):
        top, left = gap + (index // 10) * cell, gap + (index % 10) * cell
        canvas[top:top + 25 * upscale, left:left + 25 * upscale] = cv2.resize(
            patch, (25 * upscale, 25 * upscale), interpolation=cv2.INTER_CUBIC)
    return cv2.cvtColor((canvas * 255).astype(np.uint8), cv2.COLOR_GRAY2BGR)


def lfw_cell_of(xyxy: np.ndarray, upscale: int = 2, gap: int = 20) -> np.ndarray:
    """The (row, column) of the mosaic cell each box's centre falls in."""
    centres = (xyxy[:, :2] + xyxy[:, 2:]) / 2 - gap
    return (centres // (25 * upscale + gap)).astype(int)[:, ::-1]


def _save(graph, path: Path) -> Path:
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid('', 13)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path


def _constant(name: str, values) -> onnx.NodeProto:
    values = np.asarray(values)
    data_type = TensorProto.INT64 if values.dtype.kind == 'i' else TensorProto.FLOAT
    return helper.make_node('Constant', [], [name], value=helper.make_tensor(
        name + '_value', data_type, values.shape, values.ravel().tolist()))


# Rows of the GoldYOLO stand-in: [batch, class, x1, y1, x2, y2] in input pixels, then the
# score, which is either fixed or read from the input (channel, y, x).
GOLDYOLO_ROWS = (
    ((0, 0, 100, 50, 300, 250), ('input', 0, 240, 320)),   # red at the input centre
    ((0, 0, 400, 200, 500, 300), ('input', 2, 240, 320)),  # blue at the input centre
    ((0, 0, 10, 10, 50, 50), ('fixed', 0.9)),
    ((0, 0, 600, 400, 700, 520), ('fixed', 0.95)),         # runs past the input's edge
)


def goldyolo_stand_in(path: Path) -> Path:
    """input `images` [1, 3, 480, 640] -> output `batchno_classid_x1y1x2y2_score` [N, 7]."""
    nodes, rows = [], []
    for index, (box, (kind, *score)) in enumerate(GOLDYOLO_ROWS):
        nodes.append(_constant(f'box{index}', [list(map(float, box))]))
        if kind == 'fixed':
            nodes.append(_constant(f'score{index}', [[score[0]]]))
        else:
            channel, y, x = score
            nodes += [_constant(f'start{index}', [0, channel, y, x]),
                      _constant(f'end{index}', [1, channel + 1, y + 1, x + 1]),
                      _constant(f'shape{index}', [1, 1]),
                      helper.make_node('Slice', ['images', f'start{index}', f'end{index}'],
                                       [f'pixel{index}']),
                      helper.make_node('Reshape', [f'pixel{index}', f'shape{index}'],
                                       [f'score{index}'])]
        nodes.append(helper.make_node('Concat', [f'box{index}', f'score{index}'],
                                      [f'row{index}'], axis=1))
        rows.append(f'row{index}')
    nodes.append(helper.make_node('Concat', rows, ['batchno_classid_x1y1x2y2_score'], axis=0))
    graph = helper.make_graph(
        nodes, 'goldyolo_stand_in',
        [helper.make_tensor_value_info('images', TensorProto.FLOAT, [1, 3, 480, 640])],
        [helper.make_tensor_value_info('batchno_classid_x1y1x2y2_score', TensorProto.FLOAT,
                                       ['N', 7])])
    return _save(graph, path)


def sixdrepnet_stand_in(path: Path) -> Path:
    """input `input` [N, 3, 224, 224] -> output [N, 3]: each channel's mean over the crop, in
    the place of yaw, pitch, roll."""
    graph = helper.make_graph(
        [helper.make_node('ReduceMean', ['input'], ['yaw_pitch_roll'], axes=[2, 3], keepdims=0)],
        'sixdrepnet_stand_in',
        [helper.make_tensor_value_info('input', TensorProto.FLOAT, ['N', 3, 224, 224])],
        [helper.make_tensor_value_info('yaw_pitch_roll', TensorProto.FLOAT, ['N', 3])])
    return _save(graph, path)


def identity_graph(path: Path) -> Path:
    """A valid ONNX file that is no model the face node knows."""
    graph = helper.make_graph(
        [helper.make_node('Identity', ['x'], ['y'])], 'identity',
        [helper.make_tensor_value_info('x', TensorProto.FLOAT, [1, 4])],
        [helper.make_tensor_value_info('y', TensorProto.FLOAT, [1, 4])])
    return _save(graph, path)
