"""Faces to person tracks: the geometry of the match, the person answers a frame is matched
with (and the wait for them), the face node's own ids, and reading person messages."""

import threading
import time

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point

from dec_interfaces.msg import PersonDetection
from face_detection.core.face_association import associate
from face_detection.core.face_boxes import iou_matrix
from face_detection.core.face_ids import OWN_ID_BASE, OwnFaceIds
from face_detection.core.person_tracks import PersonBoxes, PersonTracks
from face_detection.face_detection_implementation import person_boxes


def boxes(*rows):
    return np.array(rows, np.float64).reshape(-1, 4)


# --- geometry ---------------------------------------------------------------------------------

def test_a_face_in_the_top_of_a_person_box_belongs_to_that_person():
    assert associate(boxes((70, 20, 130, 90)), boxes((0, 0, 200, 600))) == [0]


def test_a_face_low_in_a_person_box_or_outside_it_belongs_to_nobody():
    persons = boxes((0, 0, 200, 600))
    assert associate(boxes((70, 400, 130, 470)), persons) == [None]   # lower half
    assert associate(boxes((300, 20, 360, 90)), persons) == [None]    # beside
    assert associate(boxes((170, 20, 250, 90)), persons) == [None]    # mostly outside


def test_a_near_person_keeps_their_face_where_iou_would_give_it_to_a_far_one():
    near_face, far_face = (70, 20, 130, 90), (125, 10, 165, 60)
    near_person, far_person = (0, 0, 200, 600), (100, 0, 180, 200)
    faces, persons = boxes(near_face, far_face), boxes(near_person, far_person)
    # IoU prefers the far person's small box for the near face: the reason not to use it
    assert iou_matrix(faces, persons)[0].argmax() == 1
    assert associate(faces, persons) == [0, 1]


def test_a_face_inside_two_boxes_goes_to_the_person_whose_centre_line_it_is_on():
    persons = boxes((0, 0, 200, 600), (120, 0, 320, 600))
    assert associate(boxes((190, 20, 250, 90)), persons) == [1]
    assert associate(boxes((70, 20, 130, 90), (190, 20, 250, 90)), persons) == [0, 1]


def test_each_person_gets_at_most_one_face():
    faces = boxes((70, 20, 130, 90), (80, 100, 120, 140))
    assert sorted(associate(faces, boxes((0, 0, 200, 600))), key=str) == [0, None]


def test_nothing_to_match_gives_no_matches():
    assert associate(boxes(), boxes((0, 0, 200, 600))) == []
    assert associate(boxes((70, 20, 130, 90)), boxes()) == [None]


# --- person answers for a face frame -----------------------------------------------------------

TIMEOUT_S = 1.0
FRAME_NS = 66_666_667


def answer(stamp_ns):
    return PersonBoxes(stamp_ns, ('1',), boxes((0, 0, 200, 600)))


def test_the_answer_for_the_same_frame_is_used_at_once():
    tracks = PersonTracks(TIMEOUT_S)
    for frame in range(3):
        tracks.add(answer(frame * FRAME_NS))
    assert tracks.for_frame(FRAME_NS).stamp_ns == FRAME_NS


def test_a_frame_waits_for_its_answer_while_person_detection_is_alive():
    tracks = PersonTracks(TIMEOUT_S)
    tracks.add(answer(0))
    later = threading.Timer(0.1, tracks.add, args=(answer(FRAME_NS),))
    later.start()
    started = time.monotonic()
    try:
        assert tracks.for_frame(FRAME_NS).stamp_ns == FRAME_NS
    finally:
        later.join()
    assert time.monotonic() - started < TIMEOUT_S


def test_a_frame_that_person_detection_skipped_takes_the_nearest_answer_at_once():
    tracks = PersonTracks(TIMEOUT_S)
    tracks.add(answer(0))
    tracks.add(answer(3 * FRAME_NS))
    started = time.monotonic()
    assert tracks.for_frame(2 * FRAME_NS).stamp_ns == 3 * FRAME_NS
    assert time.monotonic() - started < 0.1


def test_answers_older_than_the_timeout_are_not_used():
    tracks = PersonTracks(TIMEOUT_S)
    tracks.add(answer(0))
    tracks.add(answer(int(5e9)))   # person detection moved on: nothing to wait for
    assert tracks.for_frame(int(2.5e9)) is None


def test_without_person_detection_a_frame_does_not_wait():
    tracks = PersonTracks(TIMEOUT_S)
    started = time.monotonic()
    assert tracks.for_frame(FRAME_NS) is None
    assert time.monotonic() - started < 0.1


def test_the_first_frame_waits_for_a_person_detection_that_is_there():
    tracks = PersonTracks(TIMEOUT_S, source_present=lambda: True)
    first = threading.Timer(0.1, tracks.add, args=(answer(0),))
    first.start()
    try:
        assert tracks.for_frame(0).stamp_ns == 0
    finally:
        first.join()


def test_at_start_up_a_frame_waits_for_a_person_detection_not_yet_discovered():
    tracks = PersonTracks(TIMEOUT_S, source_present=lambda: False, startup_grace_s=3.0)
    first = threading.Timer(1.5, tracks.add, args=(answer(0),))   # beyond the 1 s timeout
    first.start()
    try:
        assert tracks.for_frame(0).stamp_ns == 0
    finally:
        first.join()


def test_after_the_start_up_grace_a_frame_without_person_detection_does_not_wait():
    tracks = PersonTracks(TIMEOUT_S, source_present=lambda: False, startup_grace_s=0.2)
    started = time.monotonic()
    assert tracks.for_frame(0) is None                   # waited, in the grace
    assert time.monotonic() - started == pytest.approx(TIMEOUT_S, abs=0.3)
    started = time.monotonic()
    assert tracks.for_frame(FRAME_NS) is None
    assert time.monotonic() - started < 0.1


def test_a_wait_for_an_answer_that_never_comes_ends_at_the_timeout():
    tracks = PersonTracks(0.3)
    tracks.add(answer(0))
    started = time.monotonic()
    assert tracks.for_frame(FRAME_NS).stamp_ns == 0   # the previous frame's, within 0.3 s
    assert time.monotonic() - started == pytest.approx(0.3, abs=0.2)


# --- own ids ----------------------------------------------------------------------------------

def test_own_ids_are_above_person_ids_and_last_while_the_face_stays():
    ids = OwnFaceIds()
    first = ids.assign(boxes((100, 100, 160, 170), (400, 100, 460, 170)))
    assert first == [str(OWN_ID_BASE + 1), str(OWN_ID_BASE + 2)]
    # the same faces, moved a little and listed the other way round
    assert ids.assign(boxes((405, 102, 465, 172), (104, 99, 164, 169))) == first[::-1]
    # one face jumped away: a new face, a new id
    assert ids.assign(boxes((105, 100, 165, 170), (10, 300, 70, 370))) == [
        first[0], str(OWN_ID_BASE + 3)]
    assert ids.assign(boxes()) == []


# --- person messages --------------------------------------------------------------------------

def person_message(ids, classes, centres, sizes):
    msg = PersonDetection()
    msg.header.stamp = Time(sec=3, nanosec=5)
    msg.person_label_id, msg.class_names = list(ids), list(classes)
    msg.centroids = [Point(x=float(x), y=float(y), z=2.0) for x, y in centres]
    msg.width = [float(w) for w, _ in sizes]
    msg.height = [float(h) for _, h in sizes]
    msg.class_ids = [0] * len(classes)
    msg.confidences = [0.8] * len(classes)
    msg.positions = [Point(x=0.0, y=0.0, z=2.0) for _ in classes]
    return msg


def test_only_person_tracks_are_read_from_a_person_message():
    persons = person_boxes(person_message(['4', '9'], ['dog', 'person'],
                                          [(50, 60), (300, 240)], [(40, 30), (100, 400)]))
    assert persons.stamp_ns == 3_000_000_005 and persons.track_ids == ('9',)
    np.testing.assert_allclose(persons.xyxy, [[250, 40, 350, 440]])


def test_a_person_message_with_arrays_of_different_lengths_is_refused():
    with pytest.raises(ValueError, match='different lengths'):
        person_boxes(person_message(['4', '9'], ['person'], [(50, 60)], [(40, 30)]))
