"""Person detectors on real photos with people (hand-checked boxes in dec_bags.real_people),
and the layouts of the optional candidates (CenterNet, MoveNet MultiPose) on small ONNX graphs
with their exact signatures: decoding, the input each is fed, the choice by layout."""

from pathlib import Path

import numpy as np
import onnx
import pytest
from onnx import TensorProto, helper

from dec_bags import real_people
from person_detection.core.detectors import (COCO_CLASSES, CenterNetDetector, MoveNetMultiPoseDetector,
                                        NanoDetDetector, class_ids_for, load_detector)
from person_detection.person_detection_parameters import PARAMETERS

MODELS = Path(__file__).resolve().parents[2] / 'person_detection' / 'models'
TRACK_START = next(spec.default for spec in PARAMETERS if spec.name == 'trackThreshold')


@pytest.fixture(scope='module')
def group_photos():
    photos = real_people.camera_photos(['bus', 't1'])
    assert set(photos) == {'bus', 't1'}, 'the ultralytics and insightface wheels (pip)'
    return photos


def _found(detector, frame, truth, score):
    people = detector.detect(frame, score, class_ids_for(detector.class_names, ['person']),
                             0.45)
    return real_people.people_found(truth, people.xyxy, people.confidence)


@pytest.mark.parametrize('model, found_at_track_start', [
    # as measured by scripts/bench detectors: people found in bus (4) and t1 (6) at the score
    # from which the node starts a track (trackThreshold)
    ('person_detection_nanodet_m_384x512', (3, 6)),    # the default
    ('person_detection_nanodet_m', (2, 6))])           # the previous default, 416x416
def test_nanodet_finds_the_people_of_the_group_photos(group_photos, model,
                                                      found_at_track_start):
    detector = load_detector(MODELS / f'{model}.onnx', threads=1)
    assert isinstance(detector, NanoDetDetector)
    bus, t1 = (_found(detector, *group_photos[name], TRACK_START) for name in ('bus', 't1'))
    # IoU >= 0.5 with the hand-checked boxes, nothing else reported in t1
    assert (bus[0], t1[0]) == found_at_track_start and t1[1] == 0


def test_nanodet_at_384x512_takes_the_camera_frame_unsqueezed():
    detector = load_detector(MODELS / 'person_detection_nanodet_m_384x512.onnx', threads=1)
    assert (detector.input_height, detector.input_width) == (384, 512)
    tensor, transform = detector.prepare(np.zeros((480, 640, 3), np.uint8))
    assert tensor.shape == (1, 3, 384, 512)
    assert transform.scale_x == transform.scale_y == pytest.approx(0.8)


@pytest.mark.parametrize('entry, expected_type, least', [
    ('person_detection_centernet', CenterNetDetector, 6),
    ('person_detection_movenet_multipose', MoveNetMultiPoseDetector, 3)])
def test_a_provisioned_candidate_finds_people_in_the_group_photos(group_photos, entry,
                                                                  expected_type, least):
    path = MODELS / f'{entry}.onnx'
    if not path.is_file():
        pytest.skip(f'optional model: .venv/bin/python scripts/models/provision.py --only '
                    f'{entry}')
    detector = load_detector(path, threads=1)
    assert isinstance(detector, expected_type)
    # as measured by scripts/bench detectors: 7 of 10 (CenterNet), 3 of 10 (MoveNet) at 0.3
    found = sum(_found(detector, frame, truth, 0.3)[0]
                for frame, truth in group_photos.values())
    assert found >= least


def _save(graph, path):
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid('', 13)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path


def _centernet_graph(path, top):
    """CenterNet's signature: tower_0/images:0 [1, 512, 512, 3] -> wh, keypoints and the top
    100 [1, 100, 6]; the score column scaled by the mean red level / 255 of the input, so a
    test sees the channel order and scale it was fed."""
    constant = onnx.numpy_helper.from_array
    nodes = [
        helper.make_node('Slice', ['tower_0/images:0', 'first', 'second', 'last_axis'],
                         ['red']),
        helper.make_node('ReduceMean', ['red'], ['red_mean'], keepdims=0),
        helper.make_node('Div', ['red_mean', 'full'], ['red_share']),
        helper.make_node('Mul', ['score_mask', 'red_share'], ['score_scale']),
        helper.make_node('Add', ['score_scale', 'other_columns'], ['scale']),
        helper.make_node('Mul', ['top', 'scale'], ['tower_0/detections']),
        helper.make_node('Identity', ['wh_value'], ['tower_0/wh']),
        helper.make_node('Identity', ['keypoints_value'], ['tower_0/keypoints']),
    ]
    mask = np.zeros(6, np.float32)
    mask[4] = 1
    graph = helper.make_graph(
        nodes, 'centernet_stand_in',
        [helper.make_tensor_value_info('tower_0/images:0', TensorProto.FLOAT, [1, 512, 512, 3])],
        [helper.make_tensor_value_info('tower_0/wh', TensorProto.FLOAT, [1, 128, 128, 4]),
         helper.make_tensor_value_info('tower_0/keypoints', TensorProto.FLOAT,
                                       [1, 128, 128, 80]),
         helper.make_tensor_value_info('tower_0/detections', TensorProto.FLOAT, [1, 100, 6])],
        initializer=[constant(top.astype(np.float32), 'top'),
                     constant(np.array([0], np.int64), 'first'),
                     constant(np.array([1], np.int64), 'second'),
                     constant(np.array([3], np.int64), 'last_axis'),
                     constant(np.array(255, np.float32), 'full'),
                     constant(mask, 'score_mask'), constant(1 - mask, 'other_columns'),
                     constant(np.zeros((1, 128, 128, 4), np.float32), 'wh_value'),
                     constant(np.zeros((1, 128, 128, 80), np.float32), 'keypoints_value')])
    return _save(graph, path)


def test_centernet_layout_decodes_filters_and_maps_to_the_image(tmp_path):
    top = np.zeros((1, 100, 6), np.float32)
    # (x1, y1, x2, y2) in 512 x 512 input pixels, score, COCO class
    top[0, 0] = (128, 64, 256, 448, 0.9, 0)       # person
    top[0, 1] = (130, 66, 258, 450, 0.8, 0)       # its twin, suppressed
    top[0, 2] = (300, 300, 400, 400, 0.7, 16)     # dog
    top[0, 3] = (10, 10, 50, 50, 0.2, 0)          # below the threshold
    detector = load_detector(_centernet_graph(tmp_path / 'centernet.onnx', top))
    assert isinstance(detector, CenterNetDetector) and detector.class_names == COCO_CLASSES
    red = np.zeros((480, 640, 3), np.uint8)
    red[:, :, 2] = 255                             # BGR: red, which the model gets as RGB 255
    people = detector.detect(red, 0.5, class_ids_for(COCO_CLASSES, ['person']), 0.45)
    assert len(people) == 1
    assert people.xyxy[0] == pytest.approx([160, 60, 320, 420])   # x 640/512, y 480/512
    assert people.confidence[0] == pytest.approx(0.9)
    everything = detector.detect(red, 0.5, None, 0.45)
    assert sorted(COCO_CLASSES[c] for c in everything.class_id) == ['dog', 'person']
    blue = np.zeros((480, 640, 3), np.uint8)
    blue[:, :, 0] = 255
    assert len(detector.detect(blue, 0.5, None, 0.45)) == 0    # red 0: the scores are 0


def _movenet_graph(path, people):
    """MoveNet MultiPose's signature: input int32 [1, height, width, 3] -> output_0
    [1, 6, 56]; each person's box score scaled by the mean red level / 255 of the input."""
    constant = onnx.numpy_helper.from_array
    nodes = [
        helper.make_node('Cast', ['input'], ['pixels'], to=TensorProto.FLOAT),
        helper.make_node('Slice', ['pixels', 'first', 'second', 'last_axis'], ['red']),
        helper.make_node('ReduceMean', ['red'], ['red_mean'], keepdims=0),
        helper.make_node('Div', ['red_mean', 'full'], ['red_share']),
        helper.make_node('Mul', ['score_mask', 'red_share'], ['score_scale']),
        helper.make_node('Add', ['score_scale', 'other_columns'], ['scale']),
        helper.make_node('Mul', ['people', 'scale'], ['output_0']),
    ]
    mask = np.zeros(56, np.float32)
    mask[55] = 1
    graph = helper.make_graph(
        nodes, 'movenet_multipose_stand_in',
        [helper.make_tensor_value_info('input', TensorProto.INT32, [1, 'height', 'width', 3])],
        [helper.make_tensor_value_info('output_0', TensorProto.FLOAT, [1, 6, 56])],
        initializer=[constant(people.astype(np.float32), 'people'),
                     constant(np.array([0], np.int64), 'first'),
                     constant(np.array([1], np.int64), 'second'),
                     constant(np.array([3], np.int64), 'last_axis'),
                     constant(np.array(255, np.float32), 'full'),
                     constant(mask, 'score_mask'), constant(1 - mask, 'other_columns')])
    return _save(graph, path)


def test_movenet_multipose_layout_decodes_letterboxed_boxes(tmp_path):
    people = np.zeros((1, 6, 56), np.float32)
    # 17 keypoints (y, x, score), then ymin, xmin, ymax, xmax, score, normalised to the input
    people[0, 0, 51:] = (0.25, 0.5, 0.75, 0.75, 0.8)
    people[0, 1, 51:] = (0.1, 0.1, 0.2, 0.2, 0.1)    # a weak one
    detector = load_detector(_movenet_graph(tmp_path / 'movenet.onnx', people))
    assert isinstance(detector, MoveNetMultiPoseDetector)
    assert detector.class_names == ('person',)
    assert (detector.input_height, detector.input_width) == (256, 320)
    detector.warm_up()
    red = np.zeros((480, 640, 3), np.uint8)
    red[:, :, 2] = 255
    found = detector.detect(red, 0.5, class_ids_for(detector.class_names, ['person']), 0.45)
    # 640x480 into 320x256: scale 0.5, 8 rows of padding above; box x 160-240, y 64-192
    assert len(found) == 1
    assert found.xyxy[0] == pytest.approx([320, 112, 480, 368])
    # the padding rows are grey (red 114), the image red 255
    assert found.confidence[0] == pytest.approx(0.8 * (240 * 255 + 16 * 114) / 256 / 255,
                                                abs=1e-3)


def test_people_found_matches_each_true_box_once():
    truth = np.array([[0, 0, 100, 200], [200, 0, 300, 200]], np.float32)
    found = np.array([[5, 5, 100, 200], [0, 0, 100, 190], [400, 0, 500, 200],
                      [200, 0, 260, 200]], np.float32)
    scores = np.array([0.9, 0.8, 0.7, 0.6])
    # the twin of the first box and the far box are extra; 60 % of the second box: IoU 0.6
    assert real_people.people_found(truth, found, scores) == (2, 2)
    assert real_people.people_found(truth, found[:1], scores[:1]) == (1, 0)
    assert real_people.people_found(truth, found[:0], scores[:0]) == (0, 0)


def test_fit_into_camera_keeps_the_ratio_and_maps_the_boxes():
    portrait = np.full((1080, 810, 3), 200, np.uint8)
    frame, boxes = real_people.fit_into_camera(portrait,
                                               [(0, 0, 810, 1080), (405, 540, 810, 1080)])
    assert frame.shape == (480, 640, 3)
    # 810x1080 -> 360x480, centred: 140 black columns each side
    assert frame[:, :140].max() == 0 and frame[:, 500:].max() == 0
    assert frame[:, 140:500].min() == 200
    assert boxes == pytest.approx(np.array([[140, 0, 500, 480], [320, 240, 500, 480]]))


def test_well_in_view_leaves_out_entering_and_leaving():
    frames = real_people.well_in_view(0, 300)
    first_start, first_end = real_people.PEOPLE_IN_VIEW[0]
    margin = real_people.WELL_IN_VIEW_MARGIN
    assert frames[0] == (first_start + margin, 0)
    assert (first_end - margin, 0) in frames and (first_end - margin + 1, 0) not in frames
    assert {person for _frame, person in frames} == {0, 1}
