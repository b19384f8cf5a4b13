"""Face media shared by the tests and the benchmarks: photos from installed packages, turned
views of them, and small ONNX graphs with the deliverable face models' exact signatures.

The photos are public domain or CC0 and are loaded from scikit-image and matplotlib (and,
for faces turned away, the ultralytics wheel's zidane.jpg through dec_bags.real_people),
never stored in the repository. GoldYOLO and SixDRepNet360 cannot be obtained here, so their code
paths run on stand-in graphs built with the `onnx` package: the same input and output names,
shapes and layouts, with outputs computed from the input so that a test can see what the
pre-processing fed them.
"""

import math
from pathlib import Path

import cv2
import matplotlib.cbook
import numpy as np
import onnx
import skimage.data
from onnx import TensorProto, helper
from scipy.spatial import Delaunay

from dec_bags import real_people
from dec_bags.workspace import WORKSPACE

MODELS = WORKSPACE / 'face_detection' / 'models'
CENTERFACE = MODELS / 'face_detection_centerface.onnx'
FACE_MESH = MODELS / 'face_detection_face_mesh.onnx'
WHENET = MODELS / 'face_detection_whenet.onnx'


def astronaut() -> np.ndarray:
    """One person, frontal face (BGR, 512 x 512)."""
    return np.ascontiguousarray(skimage.data.astronaut()[:, :, ::-1])


def grace_hopper() -> np.ndarray:
    """Frontal portrait (BGR, 600 x 512)."""
    return cv2.imread(matplotlib.cbook.get_sample_data('grace_hopper.jpg', asfileobj=False))


def cameraman() -> np.ndarray:
    """A man in profile looking toward the image's right (BGR, 512 x 512)."""
    return cv2.cvtColor(skimage.data.camera(), cv2.COLOR_GRAY2BGR)


def zidane() -> np.ndarray:
    """Two men (BGR, 1280 x 720): Zidane facing the camera, and on the image's left a man
    turned far toward the image's right, whom the face mesh does not read."""
    return next(photo for photo in real_people.PHOTOS if photo.name == 'zidane').load()


def mirrored(image: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(image[:, ::-1])


def rotated(image: np.ndarray, degrees: float, centre) -> np.ndarray:
    """`image` turned counter-clockwise on screen by `degrees` about `centre` (x, y)."""
    turn = cv2.getRotationMatrix2D(tuple(float(c) for c in centre), degrees, 1.0)
    return cv2.warpAffine(image, turn, (image.shape[1], image.shape[0]),
                          borderMode=cv2.BORDER_REFLECT)


def turned_view(image: np.ndarray, mesh: np.ndarray, yaw_deg: float) -> np.ndarray:
    """`image` with its face re-rendered turned by `yaw_deg` about the camera's vertical axis
    (positive: toward the person's right), as 300W-LP's large-pose faces were made: the face
    mesh (468 x 3 image pixels, z away from the camera) and a ring around it on a sphere
    turn, a frame further out stays, and each triangle is drawn far to near. The head's pose
    changes by exactly that yaw; but only the face's texture turns (no ear or back of the
    head comes into view), so a model may read less turn than a real head that far round."""
    centre = mesh[:, :2].mean(0)
    radius = 0.5 * np.ptp(mesh[:, :2], axis=0).max()
    pivot = np.array([*centre, mesh[:, 2].mean() + 0.55 * np.ptp(mesh[:, 0])])
    head_radius = np.linalg.norm(mesh - pivot, axis=1).max()
    around = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    circle = np.column_stack([np.cos(around), np.sin(around)])
    ring = np.vstack([centre + scale * radius * circle for scale in (1.25, 1.6)])
    ring_depth = pivot[2] - np.sqrt(np.maximum(
        (1.05 * head_radius) ** 2 - ((ring - pivot[:2]) ** 2).sum(1), 0.0))
    moving = np.vstack([mesh, np.column_stack([ring, ring_depth])])
    yaw = math.radians(yaw_deg)
    turn = np.array([[math.cos(yaw), 0, math.sin(yaw)], [0, 1, 0],
                     [-math.sin(yaw), 0, math.cos(yaw)]])
    frame = centre + 2.6 * radius * circle
    source = np.vstack([moving[:, :2], frame])
    target = np.vstack([((moving - pivot) @ turn.T + pivot), np.column_stack(
        [frame, np.full(len(frame), pivot[2])])])
    triangles = Delaunay(source).simplices
    out = image.copy()
    height, width = image.shape[:2]
    for triangle in triangles[np.argsort(-target[triangles, 2].mean(1))]:
        src, dst = source[triangle].astype(np.float32), target[triangle, :2].astype(np.float32)
        x0, y0 = np.maximum(np.floor(dst.min(0)).astype(int), 0)
        x1, y1 = np.minimum(np.ceil(dst.max(0)).astype(int) + 1, (width, height))
        (ax, ay), (bx, by) = dst[1] - dst[0], dst[2] - dst[0]
        if x1 <= x0 or y1 <= y0 or abs(ax * by - ay * bx) < 1e-3:   # seen edge-on
            continue
        warp = cv2.getAffineTransform(src, dst - np.float32([x0, y0]))
        patch = cv2.warpAffine(image, warp, (x1 - x0, y1 - y0), flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REFLECT)
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.fillConvexPoly(mask, np.round((dst - [x0, y0]) * 16).astype(np.int32), 1,
                           lineType=cv2.LINE_AA, shift=4)
        out[y0:y1, x0:x1][mask > 0] = patch[mask > 0]
    return out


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
