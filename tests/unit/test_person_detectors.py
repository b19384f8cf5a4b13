"""Person detection's functional core: the detectors on real weights (the embedded NanoDet-m)
and, for the deliverable's YOLO11 layout that cannot be had here, on a small ONNX graph with
exactly its signature; class filter, NMS, tracking and localisation."""

from pathlib import Path

import numpy as np
import onnx
import pytest
import supervision as sv
from onnx import TensorProto, helper

from dec_common.core.depth_sampling import Intrinsics
from dec_common.core.onnx_sessions import ModelLoadError
from dec_bags.face_media import astronaut, cameraman, grace_hopper
from person_detection.core import tracking
from person_detection.core.detectors import (COCO_CLASSES, class_ids_for, kept_by,
                                        letterbox, load_detector, nms_per_class)
from person_detection.core.localization import locate
from person_detection.core.tracking import PersonTracker

WORKSPACE = Path(__file__).resolve().parents[2]
NANODET = WORKSPACE / 'person_detection' / 'models' / 'person_detection_nanodet_m.onnx'


@pytest.fixture(scope='module')
def nanodet():
    detector = load_detector(NANODET, threads=1)
    detector.warm_up()
    return detector


@pytest.mark.parametrize('photo', [astronaut, grace_hopper, cameraman])
def test_nanodet_finds_the_person_in_each_packaged_photo(nanodet, photo):
    image = photo()
    found = nanodet.detect(image, 0.5, class_ids_for(nanodet.class_names, ['person']), 0.45)
    assert len(found) == 1
    x1, y1, x2, y2 = found.xyxy[0]
    height, width = image.shape[:2]
    # the person fills most of each photo
    assert (x2 - x1) * (y2 - y1) > 0.4 * width * height
    assert 0 <= x1 < x2 <= width and 0 <= y1 < y2 <= height


def test_class_filter_person_versus_all(nanodet):
    image = grace_hopper()
    people = nanodet.detect(image, 0.4, class_ids_for(nanodet.class_names, ['person']), 0.45)
    everything = nanodet.detect(image, 0.4, class_ids_for(nanodet.class_names, ['all']), 0.45)
    assert {nanodet.class_names[c] for c in people.class_id} == {'person'}
    assert {'person', 'tie'} <= {nanodet.class_names[c] for c in everything.class_id}
    with pytest.raises(ValueError, match="unknown class name"):
        class_ids_for(nanodet.class_names, ['persn'])


def test_boxes_not_from_the_detector_are_kept_as_the_detector_would_keep_them(nanodet):
    """The tracker's predicted boxes on a frame the detector skips obey the threshold and
    classes of that frame, as the detector's own would (a live change holds at once)."""
    image = grace_hopper()
    everything = nanodet.detect(image, 0.3, None, 0.45)
    people_filter = class_ids_for(nanodet.class_names, ['person'])
    for threshold, classes in ((0.3, people_filter), (0.6, None), (0.6, people_filter)):
        direct = nanodet.detect(image, threshold, classes, 0.45)
        kept = kept_by(everything, threshold, classes)
        assert sorted(kept.confidence.tolist()) == pytest.approx(
            sorted(direct.confidence.tolist()))
    assert len(kept_by(everything, 0.3, class_ids_for(nanodet.class_names, ['dog']))) == 0
    assert len(kept_by(everything, 1.0, None)) == 0
    assert len(kept_by(everything, 0.3, None)) == len(everything) > 1


def test_letterbox_keeps_the_aspect_ratio_and_maps_boxes_back():
    image = np.zeros((300, 600, 3), np.uint8)
    tensor, transform = letterbox(image, 640, 640)
    assert tensor.shape == (1, 3, 640, 640)
    assert transform.scale_x == transform.scale_y == pytest.approx(640 / 600)
    assert transform.pad_y == 160 and transform.pad_x == 0
    # the padding is grey, the image band black
    assert tensor[0, :, 0, 0] == pytest.approx([114 / 255] * 3)
    assert tensor[0, :, 320, 320] == pytest.approx([0, 0, 0])
    boxes = transform.to_image(np.array([[64.0, 160 + 64.0, 640.0, 480.0]]), 600, 300)
    assert boxes[0] == pytest.approx([60, 60, 600, 300])


def test_nms_is_per_class_with_its_own_threshold():
    boxes = np.array([[0, 0, 100, 100], [5, 5, 100, 100], [5, 5, 100, 100]], np.float32)
    scores = np.array([0.9, 0.8, 0.7], np.float32)
    classes = np.array([0, 0, 1])
    assert sorted(nms_per_class(boxes, scores, classes, 0.5)) == [0, 2]
    assert sorted(nms_per_class(boxes, scores, classes, 0.95)) == [0, 1, 2]


def _yolo11_graph(path: Path, predictions: np.ndarray, names) -> Path:
    """A stand-in with the Ultralytics YOLO11 export's signature: images [1, 3, 640, 640] ->
    output0 [1, 4 + classes, 8400], class names in the metadata. It returns `predictions`
    plus 0 x the input's mean, so the input is consumed like a real network's."""
    nodes = [
        helper.make_node('ReduceMean', ['images'], ['mean'], keepdims=0),
        helper.make_node('Mul', ['mean', 'zero'], ['nothing']),
        helper.make_node('Add', ['predictions', 'nothing'], ['output0']),
    ]
    graph = helper.make_graph(
        nodes, 'yolo11_stand_in',
        [helper.make_tensor_value_info('images', TensorProto.FLOAT, [1, 3, 640, 640])],
        [helper.make_tensor_value_info('output0', TensorProto.FLOAT, list(predictions.shape))],
        initializer=[onnx.numpy_helper.from_array(predictions.astype(np.float32), 'predictions'),
                     onnx.numpy_helper.from_array(np.zeros((), np.float32), 'zero')])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid('', 13)])
    model.ir_version = 8
    helper.set_model_props(model, {'names': repr(dict(enumerate(names)))})
    onnx.save(model, path)
    return path


def test_yolo11_layout_decodes_filters_and_maps_to_the_image(tmp_path):
    names = ['person', 'bicycle', 'dog']
    predictions = np.zeros((1, 4 + len(names), 8400), np.float32)
    # (cx, cy, w, h) in network pixels, then class scores; no objectness column
    candidates = [((320, 320, 100, 200), (0.9, 0, 0)), ((322, 318, 100, 200), (0.8, 0, 0)),
                  ((100, 300, 50, 50), (0, 0, 0.7)), ((500, 300, 50, 50), (0.2, 0, 0))]
    for index, (box, scores) in enumerate(candidates):
        predictions[0, :4, index] = box
        predictions[0, 4:, index] = scores
    detector = load_detector(_yolo11_graph(tmp_path / 'person_detection_yolov11m.onnx',
                                           predictions, names))
    assert detector.class_names == tuple(names)
    image = np.zeros((480, 640, 3), np.uint8)     # letterboxed: scale 1, 80 px pad above
    people = detector.detect(image, 0.5, class_ids_for(names, ['person']), 0.45)
    assert len(people) == 1                        # the overlapping twin suppressed
    assert people.xyxy[0] == pytest.approx([270, 140, 370, 340])
    assert people.confidence[0] == pytest.approx(0.9)
    everything = detector.detect(image, 0.5, None, 0.45)
    assert sorted(names[c] for c in everything.class_id) == ['dog', 'person']


def test_a_broken_model_file_is_named(tmp_path):
    truncated = tmp_path / 'person_detection_nanodet_m.onnx'
    truncated.write_bytes(NANODET.read_bytes()[:100_000])
    with pytest.raises(ModelLoadError, match='does not load'):
        load_detector(truncated)
    with pytest.raises(ModelLoadError, match='not found'):
        load_detector(tmp_path / 'missing.onnx')


def test_tracker_keeps_ids_and_is_updated_on_empty_frames():
    tracker = PersonTracker(0.25, track_buffer=2, match_iou=0.2, frame_rate=30,
                            confirmation_frames=1)

    def frame(*boxes):
        return sv.Detections(xyxy=np.array(boxes, np.float32).reshape(-1, 4),
                             confidence=np.full(len(boxes), 0.9, np.float32),
                             class_id=np.zeros(len(boxes), int))
    first = tracker.update(frame([10, 10, 50, 90], [200, 10, 240, 90]))
    second = tracker.update(frame([12, 10, 52, 90], [202, 10, 242, 90]))
    assert len(first) == 2 and list(second.tracker_id) == list(first.tracker_id)
    for _ in range(5):                  # longer than the buffer: the tracks end
        assert len(tracker.update(sv.Detections.empty())) == 0
    again = tracker.update(frame([12, 10, 52, 90]))
    # a track of its own at once (confirmation_frames=1), with a new id
    assert len(again) == 1 and again.tracker_id[0] not in first.tracker_id


def _detections(boxes, confidence):
    return sv.Detections(xyxy=np.array(boxes, np.float32).reshape(-1, 4),
                         confidence=np.full(len(boxes), confidence, np.float32),
                         class_id=np.zeros(len(boxes), int))


def _walk(frames, step=4):
    """A person walking right, one box per frame."""
    return [[100 + step * k, 50, 180 + step * k, 300] for k in range(frames)]


@pytest.mark.parametrize('low_scores_reach_the_tracker', [True, False])
def test_a_track_is_kept_and_reported_through_a_low_confidence_stretch(
        low_scores_reach_the_tracker):
    """BYTETrack's second association: detections between confidenceThreshold (0.1) and
    trackThreshold (0.4) keep the track. Filtered out before it (the old 0.5 gate), the person
    is not reported for the whole stretch."""
    tracker = PersonTracker(0.4, track_buffer=30, match_iou=0.2, frame_rate=15,
                            confirmation_frames=1)
    boxes = _walk(20)
    confidences = [0.8] * 5 + [0.25] * 10 + [0.8] * 5      # blurred or half hidden
    reported = []
    for box, confidence in zip(boxes, confidences):
        gate = 0.1 if low_scores_reach_the_tracker else 0.5
        detections = _detections([box] if confidence >= gate else [], confidence)
        reported.append(list(tracker.update(detections).tracker_id))
    ids = {i for frame in reported for i in frame}
    assert len(ids) == 1                                  # one id before, during and after
    stretch = reported[5:15]
    if low_scores_reach_the_tracker:
        assert all(frame == [next(iter(ids))] for frame in stretch)
    else:
        assert all(frame == [] for frame in stretch)


def test_a_weak_detection_starts_no_track_of_its_own():
    tracker = PersonTracker(0.4, track_buffer=30, match_iou=0.2, frame_rate=15,
                            confirmation_frames=1)
    for box in _walk(5):
        assert len(tracker.update(_detections([box], 0.3))) == 0


@pytest.mark.parametrize('match_iou, same_track', [(0.2, True), (0.6, False)])
def test_match_threshold_is_the_smallest_overlap_that_matches(match_iou, same_track):
    """A box that jumps to IoU 0.28 with its track matches at matchThreshold 0.2, not at 0.6."""
    tracker = PersonTracker(0.4, track_buffer=30, match_iou=match_iou, frame_rate=15,
                            confirmation_frames=1)
    first = tracker.update(_detections([[100, 50, 180, 300]], 1.0))
    jumped = tracker.update(_detections([[145, 50, 225, 300]], 1.0))   # IoU 35 / 125
    assert len(first) == 1
    if same_track:
        assert list(jumped.tracker_id) == list(first.tracker_id)
    else:
        # no match: a new track at once (confirmation_frames=1), with a new id
        assert len(jumped) == 1 and list(jumped.tracker_id) != list(first.tracker_id)


def test_a_new_track_is_published_once_confirmed_and_a_brief_false_positive_never():
    """trackConfirmationFrames 3: a person gets an id in his third consecutive frame (and
    keeps it); a box seen in two frames, or in three with a gap, never gets one."""
    tracker = PersonTracker(0.3, track_buffer=30, match_iou=0.2, frame_rate=15,
                            confirmation_frames=3)
    person = _walk(8)
    blip = [400, 60, 460, 200]
    frames = [[person[0], blip], [person[1], blip], [person[2]], [person[3], blip],
              [person[4]], [person[5], blip], [person[6], blip], [person[7]]]
    tracker.update(sv.Detections.empty())      # the stream has begun: no first-frame rule
    reported = [tracker.update(_detections(boxes, 0.35)) for boxes in frames]
    assert [len(r) for r in reported] == [0, 0, 1, 1, 1, 1, 1, 1]
    assert {i for r in reported for i in r.tracker_id} == {reported[2].tracker_id[0]}
    assert all(r.xyxy[0][0] < 400 for r in reported[2:])   # always the walker's box


def test_whoever_is_in_the_first_frame_has_an_id_at_once():
    """BYTETrack's own rule: tracks born in the first frame are confirmed there, so the
    people in view when the node starts are answered with ids from its first frame."""
    tracker = PersonTracker(0.3, track_buffer=30, match_iou=0.2, frame_rate=15,
                            confirmation_frames=3)
    first = tracker.update(_detections([[100, 50, 180, 300], [300, 50, 380, 300]], 0.35))
    second = tracker.update(_detections([[102, 50, 182, 300], [302, 50, 382, 300]], 0.35))
    assert len(first) == 2 and list(second.tracker_id) == list(first.tracker_id)
    newcomer = tracker.update(_detections([[104, 50, 184, 300], [500, 50, 580, 300]], 0.35))
    assert list(newcomer.tracker_id) == [first.tracker_id[0]]   # the newcomer waits


def _occluded_walk():
    """A person walking right (6 px a frame), then partly hidden by someone passing in front
    from the right: for 3 frames only a weak, narrowing sliver of him is detected (his left
    side, 60 % of his width down to 35 %), then he is hidden for 10 frames and reappears."""
    frames = []
    for k in range(31):
        x1 = 100 + 6 * k
        if k < 12 or k >= 25:
            frames.append(_detections([[x1, 50, x1 + 80, 300]], 0.8))
        elif k < 15:
            right = 220 - 4 * (k - 12)          # the edge of the person in front
            frames.append(_detections([[x1, 75, right, 300]], 0.2))
        else:
            frames.append(_detections([], 0.8))
    return frames


@pytest.mark.parametrize('size_check', [True, False])
def test_a_weak_sliver_of_a_hidden_person_does_not_cost_him_his_id(monkeypatch, size_check):
    """The people_walk case: BYTETrack's second association would match the weak slivers
    and pull the track into a small box that lags behind him, so that he gets a second id
    when he reappears. Weak boxes that do not keep the track's confident size are not
    matched: the track is lost while he is hidden, follows his course, and finds him again."""
    if not size_check:
        monkeypatch.setattr(tracking, 'WEAK_BOX_SIZE_RATIO', 0.01)
    tracker = PersonTracker(0.4, track_buffer=30, match_iou=0.2, frame_rate=15,
                            confirmation_frames=1)
    reported = [list(tracker.update(frame).tracker_id) for frame in _occluded_walk()]
    ids = {i for frame in reported for i in frame}
    if size_check:
        assert len(ids) == 1
        assert all(frame == [] for frame in reported[12:25])   # not reported while hidden
        assert all(len(frame) == 1 for frame in reported[25:])
    else:
        assert len(ids) == 2


def test_a_weak_box_of_the_tracks_size_still_keeps_it_in_view():
    tracker = PersonTracker(0.4, track_buffer=30, match_iou=0.2, frame_rate=15,
                            confirmation_frames=1)
    boxes = _walk(10)
    shrunk = [[x1, y1 + 20, x2 - 10, y2] for x1, y1, x2, y2 in boxes]   # 88 % wide, 92 % high
    confidences = [0.8] * 3 + [0.2] * 7
    reported = [list(tracker.update(_detections([box], confidence)).tracker_id)
                for box, confidence in zip(boxes[:3] + shrunk[3:], confidences)]
    assert all(frame == reported[0] for frame in reported) and len(reported[0]) == 1


def test_a_part_of_a_tracked_person_starts_no_track_of_its_own():
    """NanoDet-m also reports a head or one side of a person as a weaker box inside the
    person's: no track of its own. The same box outside the stronger one is a person."""
    tracker = PersonTracker(0.3, track_buffer=30, match_iou=0.2, frame_rate=15,
                            confirmation_frames=1)
    person, head = [100, 50, 300, 450], [170, 40, 230, 120]   # 87 % inside
    for _ in range(3):
        detections = sv.Detections(xyxy=np.array([person, head], np.float32),
                                   confidence=np.array([0.8, 0.4], np.float32),
                                   class_id=np.zeros(2, int))
        assert tracker.update(detections).xyxy.tolist() == [person]
    apart = sv.Detections(xyxy=np.array([person, [400, 40, 460, 120]], np.float32),
                          confidence=np.array([0.8, 0.4], np.float32), class_id=np.zeros(2, int))
    assert len(tracker.update(apart)) == 2


@pytest.mark.parametrize('match_iou', [0.2, 0.0])
def test_tracks_match_detections_of_their_own_class_only(match_iou):
    tracker = PersonTracker(0.4, track_buffer=30, match_iou=match_iou, frame_rate=15,
                            confirmation_frames=1)
    person = tracker.update(_detections([[100, 50, 180, 300]], 0.9))
    same_place = sv.Detections(xyxy=np.array([[102, 50, 182, 300]], np.float32),
                               confidence=np.array([0.9], np.float32), class_id=np.array([16]))
    dog = tracker.update(same_place)
    assert len(person) == 1 and len(dog) == 1
    assert dog.tracker_id[0] != person.tracker_id[0]


def test_locate_gives_exact_positions_for_known_boxes_and_nan_without_depth():
    intrinsics = Intrinsics(615.0, 615.0, 319.5, 239.5)
    depth = np.zeros((480, 640), np.float32)
    depth[100:400, 300:400] = 1.8
    tracked = sv.Detections(xyxy=np.array([[300, 100, 400, 400], [0, 0, 40, 40]], np.float32),
                            confidence=np.array([0.9, 0.6], np.float32),
                            class_id=np.array([0, 16]), tracker_id=np.array([4, 7]))
    person, dog = locate(tracked, COCO_CLASSES, depth, (640, 480), intrinsics)
    assert (person.track_id, person.class_name, dog.class_name) == ('4', 'person', 'dog')
    assert person.centroid == pytest.approx((350, 250, 1.8))
    assert person.position == pytest.approx(((349.5 - 319.5) * 1.8 / 615,
                                             (249.5 - 239.5) * 1.8 / 615, 1.8))
    assert dog.centroid[2] == 0.0 and all(np.isnan(dog.position))
    no_info, = locate(tracked[:1], COCO_CLASSES, depth, (640, 480), None)
    assert no_info.centroid[2] == pytest.approx(1.8) and all(np.isnan(no_info.position))
