"""One frame through the face pipeline: faces, gaze, owners, depth and position, warm-up,
small and border faces, and the debug image."""

import math

import numpy as np
import pytest

from dec_bags import face_media as media
from dec_common.core.depth_sampling import Intrinsics
from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.face_debug_view import annotate
from face_detection.core.face_detector import load_face_detector
from face_detection.core.face_ids import OWN_ID_BASE
from face_detection.core.face_pipeline import MIN_POSE_FACE_PX, FacePipeline
from face_detection.core.head_pose import HeadPose
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from face_detection.core.person_tracks import PersonBoxes

INTRINSICS = Intrinsics(fx=500.0, fy=500.0, cx=255.5, cy=255.5)


@pytest.fixture(scope='module')
def models():
    return (load_face_detector(media.CENTERFACE, 0.5),
            load_head_pose_estimator(media.FACE_MESH))


@pytest.fixture
def pipeline(models):
    return FacePipeline(*models, gaze_angle_deg=10.0)


def depth_like(image, metres):
    return np.full(image.shape[:2], metres, np.float32)


def test_a_frontal_face_in_mutual_gaze_with_its_depth_and_position(pipeline):
    image = media.astronaut()
    (face,) = pipeline.process(image, depth_like(image, 1.5), INTRINSICS, persons=None)
    assert face.mutual_gaze and face.person_id == '' and face.face_id == str(OWN_ID_BASE + 1)
    assert face.depth_m == pytest.approx(1.5)
    centre_x, centre_y = face.centre
    assert face.position == pytest.approx(((centre_x - 0.5 - 255.5) * 1.5 / 500,
                                           (centre_y - 0.5 - 255.5) * 1.5 / 500, 1.5))


def test_a_profile_is_not_in_mutual_gaze(pipeline):
    image = media.cameraman()
    (face,) = pipeline.process(image, depth_like(image, 2.0), INTRINSICS, persons=None)
    assert not face.mutual_gaze and face.pose.yaw < -30


def test_a_face_inside_a_person_box_takes_the_track_id(pipeline):
    image = media.astronaut()
    persons = PersonBoxes(0, ('7', '8'), np.array([[60, 20, 400, 512], [420, 0, 512, 300]],
                                                  np.float32))
    (face,) = pipeline.process(image, depth_like(image, 1.5), INTRINSICS, persons)
    assert (face.face_id, face.person_id) == ('7', '7')


def test_without_depth_or_camera_info_depth_is_zero_and_position_unknown(pipeline):
    image = media.astronaut()
    (face,) = pipeline.process(image, depth_like(image, 0.0), INTRINSICS, persons=None)
    assert face.depth_m == 0.0 and all(math.isnan(v) for v in face.position)
    (face,) = pipeline.process(image, depth_like(image, 1.5), None, persons=None)
    assert face.depth_m == pytest.approx(1.5) and all(math.isnan(v) for v in face.position)


def test_a_face_cut_by_the_border_is_kept_inside_the_image(pipeline):
    image = np.ascontiguousarray(media.astronaut()[:, 215:])   # the face's left half is gone
    faces = pipeline.process(image, depth_like(image, 1.5), INTRINSICS, persons=None)
    assert len(faces) == 1
    x1, y1, x2, y2 = faces[0].xyxy
    assert 0 <= x1 < x2 <= image.shape[1] and 0 <= y1 < y2 <= image.shape[0]


class CountingHeadPose:
    """Records the faces it was asked about."""

    def __init__(self):
        self.calls = []

    def estimate(self, bgr, faces):
        self.calls.append(len(faces))
        return [HeadPose(1.0, 2.0, 3.0)] * len(faces)


class FixedDetector:

    def __init__(self, faces):
        self.faces, self.calls = faces, 0

    def detect(self, bgr):
        self.calls += 1
        return self.faces


def test_faces_too_small_for_a_head_pose_are_kept_with_an_unknown_pose():
    small = MIN_POSE_FACE_PX - 1
    faces = FaceBoxes(np.array([[10, 10, 10 + small, 10 + small], [100, 100, 160, 170]],
                               np.float32), np.array([0.9, 0.8], np.float32))
    head_pose = CountingHeadPose()
    pipeline = FacePipeline(FixedDetector(faces), head_pose, gaze_angle_deg=10.0)
    tiny, large = pipeline.process(np.zeros((480, 640, 3), np.uint8),
                                   np.zeros((480, 640), np.float32), None, None)
    assert head_pose.calls == [1]
    assert math.isnan(tiny.pose.yaw) and not tiny.mutual_gaze
    assert large.pose == HeadPose(1.0, 2.0, 3.0) and large.mutual_gaze


def test_warm_up_runs_both_models_once():
    detector, head_pose = FixedDetector(FaceBoxes.empty()), CountingHeadPose()
    FacePipeline(detector, head_pose, gaze_angle_deg=10.0).warm_up()
    assert detector.calls == 1 and head_pose.calls == [1]


def test_the_debug_image_marks_the_faces(pipeline):
    image = media.astronaut()
    faces = pipeline.process(image, depth_like(image, 1.5), INTRINSICS, persons=None)
    debug = annotate(image, faces)
    assert debug.shape == image.shape and debug.dtype == np.uint8
    x1, y1, x2, y2 = (int(v) for v in faces[0].xyxy)
    changed = np.any(debug != image, axis=2)
    assert changed[y1:y2 + 2, x1:x2 + 2].sum() > 2 * (x2 - x1)   # box edge and axes
    assert not changed[400:, :100].any()                          # far from the face: as it was
