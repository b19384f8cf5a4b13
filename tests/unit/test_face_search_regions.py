"""Faces searched for only where the person boxes are (faceSearchArea persons): the regions,
and, on real group photos with hand-checked person boxes, that they find every face the
whole frame gives that could be tied to a person, reading fewer pixels."""

import cv2
import numpy as np
import pytest

from dec_bags import face_media as media
from dec_bags import real_people
from face_detection.core.face_association import associate
from face_detection.core.face_boxes import iou_matrix
from face_detection.core.face_detector import load_face_detector
from face_detection.core.face_pipeline import FacePipeline
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from face_detection.core.search_regions import (CONTEXT_PX, FACE_SIDE_PX, FULL_FRAME_SHARE,
                                                MIN_SIDE, SIZE_MULTIPLE, region_scales,
                                                search_regions)

SIZE = (640, 480)
NO_FACES = np.zeros((0, 4))


def regions_of(person_xyxy, faces_xyxy=NO_FACES):
    """The regions alone (None: the whole frame)."""
    searched = search_regions(np.asarray(person_xyxy, np.float64), faces_xyxy, SIZE)
    return None if searched is None else searched[0]


def area(regions):
    return int(sum((r[2] - r[0]) * (r[3] - r[1]) for r in regions))


def contains(region, box):
    return (region[0] <= box[0] and region[1] <= box[1] and box[2] <= region[2]
            and box[3] <= region[3])


def test_a_person_region_holds_the_top_half_of_the_box_and_the_detector_sizes():
    (region,) = regions_of([[300, 100, 380, 400]])
    # the box's top half, grown by 15 % of its width (12 px) and CONTEXT_PX on every side
    grown = 12 + CONTEXT_PX
    assert contains(region, (300 - grown, 100 - grown, 380 + grown, 250 + grown))
    assert not contains(region, (300, 100, 380, 350))   # not the legs
    sides = region[2:] - region[:2]
    assert all(side % SIZE_MULTIPLE == 0 and side >= MIN_SIDE for side in sides)


def test_regions_stay_inside_the_image():
    regions = regions_of([[-40, -30, 60, 200], [600, 300, 700, 500]])
    assert len(regions) == 2
    assert (regions[:, :2] >= 0).all() and (regions[:, 2] <= 640).all()
    assert (regions[:, 3] <= 480).all()


def test_overlapping_regions_are_joined_only_where_that_reads_fewer_pixels():
    side_by_side = regions_of([[100, 100, 200, 400], [150, 100, 250, 400]])
    assert len(side_by_side) == 1            # mostly the same pixels: one region
    corner_to_corner = regions_of([[100, 50, 220, 250], [200, 140, 320, 340]])
    # the box holding both would read their empty corners too: two regions
    assert len(corner_to_corner) == 2


def test_last_frames_faces_are_searched_around_even_without_a_person():
    (region,) = regions_of(NO_FACES, np.array([[300, 200, 330, 240]]))
    assert contains(region, (260, 160, 370, 280))   # a face's side (40 px) on each side


def test_no_person_and_no_face_means_nothing_to_read():
    assert len(regions_of(NO_FACES)) == 0


def test_a_person_filling_the_frame_is_searched_in_the_whole_frame():
    assert regions_of([[20, 0, 620, 480]]) is None
    assert FULL_FRAME_SHARE < 1
    # a large person whose region stays below that share is still read as a region
    (region,) = regions_of([[200, 0, 440, 480]])
    assert 0.3 * 640 * 480 < area([region]) <= FULL_FRAME_SHARE * 640 * 480


def test_a_person_whose_face_is_known_is_read_scaled_down_not_as_the_whole_frame():
    """The person filling the frame, once his 100 px face is known: his region, read at
    FACE_SIDE_PX / 100, costs less than the frame, so the frame is no longer read whole."""
    person, face = [20, 0, 620, 480], [270, 40, 370, 140]
    assert regions_of([person]) is None
    (region,), (scale,) = search_regions(np.array([person]), np.array([face]), SIZE)
    assert contains(region, face) and area([region]) > FULL_FRAME_SHARE * 640 * 480
    assert scale == pytest.approx(FACE_SIDE_PX / 100)
    # a second person beside him, not seen yet, in a region of its own: that one full size
    regions, scales = search_regions(np.array([[20, 0, 300, 480], [420, 100, 500, 480]]),
                                     np.array([[110, 40, 210, 140]]), SIZE)
    assert len(regions) == 2
    new = [contains(r, (420, 100, 500, 290)) for r in regions]
    assert scales[new].tolist() == [1.0]
    assert scales[[not n for n in new]].tolist() == pytest.approx([FACE_SIDE_PX / 100])


@pytest.fixture(scope='module')
def detector():
    return load_face_detector(media.CENTERFACE, 0.5)


def test_a_region_is_scaled_to_its_smallest_known_face_only_when_every_person_had_one():
    person_a, person_b = [100, 100, 200, 400], [260, 100, 360, 400]
    face_a = [125, 110, 175, 170]                      # 50 x 60: its smallest side is 50
    regions = np.array([[40, 40, 440, 296]])           # one region over both heads
    (both_seen,) = region_scales(regions, np.array([person_a]), np.array([face_a]))
    assert both_seen == pytest.approx(FACE_SIDE_PX / 50)
    # a second person in the region whose face was not found: full size, so a small or
    # turned face is not lost to the scaling
    (one_unseen,) = region_scales(regions, np.array([person_a, person_b]), np.array([face_a]))
    assert one_unseen == 1.0
    # no faces before (a new person), a face smaller than FACE_SIDE_PX: never scaled up
    assert region_scales(regions, np.array([person_a]), NO_FACES)[0] == 1.0
    small = [140, 120, 160, 140]
    assert region_scales(regions, np.array([person_a]), np.array([small]))[0] == 1.0
    # a region around a face whose person was missed goes by that face
    (face_only,) = region_scales(np.array([[60, 60, 252, 252]]), NO_FACES, np.array([face_a]))
    assert face_only == pytest.approx(FACE_SIDE_PX / 50)


@pytest.fixture(scope='module')
def head_pose():
    return load_head_pose_estimator(media.FACE_MESH)


@pytest.mark.parametrize('name', real_people.GROUP_PHOTOS)
def test_on_real_group_photos_the_regions_find_every_face_a_person_can_have(
        detector, head_pose, name):
    (frame, people), = real_people.camera_photos([name]).values()
    whole = FacePipeline(detector, head_pose, 10.0).find(frame).boxes
    tied = [face for face, person in zip(whole.xyxy, associate(whole.xyxy, people))
            if person is not None]
    assert tied, 'the photo has faces in the top of its person boxes'
    found = FacePipeline(detector, head_pose, 10.0).find(frame, people)
    # the bus's four people stand small in the frame; zidane's and t1's close people fill
    # its top half, where one pass over the frame is as cheap
    if name == 'bus':
        assert area(found.regions) < 0.5 * 640 * 480
    else:
        assert found.regions is None
    iou = iou_matrix(np.array(tied), found.boxes.xyxy)
    assert (iou.max(axis=1) >= 0.7).all(), (name, iou.max(axis=1))
    # and nothing the whole frame does not give (a face cut by a region's edge, say)
    assert (iou_matrix(found.boxes.xyxy, whole.xyxy).max(axis=1) >= 0.7).all()
    assert found.boxes.landmarks is not None and len(found.poses) == len(found.boxes)


def test_a_face_whose_person_is_missed_is_kept_if_it_was_found_the_frame_before(
        detector, head_pose):
    (frame, people), = real_people.camera_photos(['zidane']).values()
    pipeline = FacePipeline(detector, head_pose, 10.0)
    first = pipeline.find(frame, people)
    assert len(first.boxes) == 2
    # person_detection misses both on the next frame: the faces are looked for where they were
    second = pipeline.find(frame, np.zeros((0, 4)))
    assert len(second.boxes) == 2
    # a new pipeline, never having seen them, finds nothing without persons
    assert len(FacePipeline(detector, head_pose, 10.0).find(frame, np.zeros((0, 4))).boxes) == 0


def test_a_known_large_face_is_found_again_in_a_region_read_scaled_down(detector, head_pose):
    """The astronaut photo at 3/4 size in the camera frame: the first frame reads her
    region full size; once her face is known the next reads it scaled down (by more than
    half) and finds the same face, with about the same head pose."""
    photo = cv2.resize(media.astronaut(), (384, 384), interpolation=cv2.INTER_AREA)
    frame = np.zeros((480, 640, 3), np.uint8)
    left, top = 128, 48
    frame[top:top + 384, left:left + 384] = photo
    truth = next(p.people for p in real_people.PHOTOS if p.name == 'astronaut')
    person = np.array(truth, np.float64) * 0.75 + [left, top, left, top]
    pipeline = FacePipeline(detector, head_pose, 10.0)
    first = pipeline.find(frame, person)
    assert first.regions is not None and (first.scales == 1.0).all() and len(first.boxes) == 1
    face_side = min(first.boxes.xyxy[0, 2:] - first.boxes.xyxy[0, :2])
    assert face_side > 2 * FACE_SIDE_PX
    second = pipeline.find(frame, person)
    assert second.scales.tolist() == pytest.approx([FACE_SIDE_PX / face_side])
    assert len(second.boxes) == 1
    assert iou_matrix(first.boxes.xyxy, second.boxes.xyxy)[0, 0] >= 0.8
    assert abs(second.poses[0].yaw - first.poses[0].yaw) < 5.0


def test_without_a_person_answer_the_whole_frame_is_read(detector, head_pose):
    found = FacePipeline(detector, head_pose, 10.0).find(media.astronaut(), None)
    assert found.regions is None and len(found.boxes) == 1


def test_a_detector_of_fixed_input_size_reads_the_whole_frame(tmp_path, head_pose):
    # GoldYOLO scales every image into 480x640: a crop would cost as much as the frame
    # (its code path on a stand-in graph of the same signature; the model is not public)
    goldyolo = load_face_detector(media.goldyolo_stand_in(tmp_path / 'goldyolo.onnx'), 0.5)
    people = np.array([[100.0, 50.0, 200.0, 400.0]])
    found = FacePipeline(goldyolo, head_pose, 10.0).find(media.astronaut(), people)
    assert found.regions is None
