"""One head-pose convention for every backend (face_detection/core/head_pose.py: 6DRepNet's
R = Rz(roll) Ry(yaw) Rx(pitch)), WHENet (the default, a real model provisioned by set-up)
and the mirror pass.

The convention is checked three ways: against 6DRepNet's own formulas written out, against
rotations about the camera's axes, and on real faces turned on screen after their own turn
(the order of the two turns is what sets the convention apart: on a face turned 45 deg, a
30 deg tilt reads 39 deg of roll in this order and 22 in the node's previous one). Each
backend must read the turned faces as the convention composes them.
"""

import math

import cv2
import numpy as np
import pytest

from dec_bags import face_media as media
from dec_bags import headpose_dev
from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.face_detector import load_face_detector
from face_detection.core.head_pose import (HeadPose, axes_from_pose, geodesic_error_deg,
                                           is_mutual_gaze, mirror_averaged,
                                           pose_from_axes, rotation_matrix)
from face_detection.core.head_pose_estimator import TurnedFaces, load_head_pose_estimator
from face_detection.core.whenet_head_pose import WhenetHeadPose, whenet_crop
from recorded_inputs import recorded_inputs


def _turn(axis, degrees):
    """The rotation by `degrees` about the optical frame's `axis` (right-handed)."""
    vector = np.zeros(3)
    vector['xyz'.index(axis)] = math.radians(degrees)
    return cv2.Rodrigues(vector)[0]


def _sixdrepnet_get_r(pitch, yaw, roll):
    """thohemp/6DRepNet sixdrepnet/utils.py get_R, written out (angles in radians)."""
    x = np.array([[1, 0, 0], [0, math.cos(pitch), -math.sin(pitch)],
                  [0, math.sin(pitch), math.cos(pitch)]])
    y = np.array([[math.cos(yaw), 0, math.sin(yaw)], [0, 1, 0],
                  [-math.sin(yaw), 0, math.cos(yaw)]])
    z = np.array([[math.cos(roll), -math.sin(roll), 0], [math.sin(roll), math.cos(roll), 0],
                  [0, 0, 1]])
    return z @ y @ x


def test_the_rotation_matrix_is_6drepnets_and_its_euler_angles_are_read_back():
    pose = HeadPose(62.0, -21.0, 34.0)
    matrix = _sixdrepnet_get_r(*np.radians([pose.pitch, pose.yaw, pose.roll]))
    np.testing.assert_allclose(rotation_matrix(pose), matrix, atol=1e-12)
    # 6DRepNet compute_euler_angles_from_rotation_matrices: x = atan2(R21, R22),
    # y = atan2(-R20, sy), z = atan2(R10, R00)
    sy = math.hypot(matrix[0, 0], matrix[1, 0])
    expected = [math.degrees(v) for v in (math.atan2(-matrix[2, 0], sy),
                                          math.atan2(matrix[2, 1], matrix[2, 2]),
                                          math.atan2(matrix[1, 0], matrix[0, 0]))]
    again = pose_from_axes(axes_from_pose(pose))
    assert (again.yaw, again.pitch, again.roll) == pytest.approx(expected, abs=1e-9)
    assert (again.yaw, again.pitch, again.roll) == pytest.approx((62.0, -21.0, 34.0))


def test_signs_and_composition_about_the_cameras_axes():
    assert pose_from_axes(np.eye(3)) == HeadPose(0.0, 0.0, 0.0)
    # turning to the person's right: the back of the head swings toward the image's right
    assert pose_from_axes(_turn('y', 30)).yaw == pytest.approx(30)
    # looking up: the back of the head drops, its axis gains +y (down in the image)
    assert pose_from_axes(_turn('x', -25)).pitch == pytest.approx(25)
    # clockwise on screen: the left-ear axis (image right) dips toward +y
    assert pose_from_axes(_turn('z', 15)).roll == pytest.approx(15)
    # Rz Ry Rx of the convention is, on the head's axes, pitch outermost, then yaw, then roll
    combined = pose_from_axes(_turn('x', -10) @ _turn('y', 20) @ _turn('z', 5))
    assert (combined.yaw, combined.pitch, combined.roll) == pytest.approx((20, 10, 5))
    # a face turned 45 deg, then tilted 30 deg on screen
    tilted = pose_from_axes(_turn('z', 30) @ _turn('y', 45))
    assert (tilted.yaw, tilted.pitch, tilted.roll) == pytest.approx((37.8, 26.6, 39.2), abs=0.1)


def test_mirroring_negates_yaw_and_roll_exactly():
    pose = HeadPose(50.0, 12.0, -25.0)
    flip = np.diag([-1.0, 1.0, 1.0])          # left-right in the image
    mirrored_axes = flip @ axes_from_pose(pose) @ flip
    again = pose_from_axes(mirrored_axes)
    # what mirror_averaged relies on: yaw and roll change sign, pitch stays
    assert (again.yaw, again.pitch, again.roll) == pytest.approx((-50.0, 12.0, 25.0))


def test_the_mirror_average_takes_yaw_round_the_circle():
    direct = np.array([[178.0, 10.0, 4.0], [20.0, -6.0, 8.0]])
    of_mirror = np.array([[178.0, 12.0, -2.0], [-24.0, -4.0, -10.0]])   # as read on mirrors
    back, side = mirror_averaged(direct, of_mirror)
    # 178 and -178 average to 180, not to 0
    assert abs(abs(back.yaw) - 180.0) < 1e-9 and back.pitch == 11.0 and back.roll == 3.0
    assert (side.yaw, side.pitch, side.roll) == pytest.approx((22.0, -5.0, 9.0))


def test_the_geodesic_error_is_the_rotation_angle_between_poses():
    assert geodesic_error_deg(HeadPose(30, 0, 0), HeadPose(30, 0, 0)) == pytest.approx(0, abs=1e-6)
    assert geodesic_error_deg(HeadPose(30, 0, 0), HeadPose(10, 0, 0)) == pytest.approx(20)
    # near profile, Euler angles far apart can be nearly the same rotation
    near_profile = HeadPose(89.0, 40.0, 40.0)
    assert geodesic_error_deg(near_profile, HeadPose(89.0, 0.0, 0.0)) < 2.0


# --- the backends on real faces ----------------------------------------------------------------

@pytest.fixture(scope='module')
def centerface():
    return load_face_detector(media.CENTERFACE, 0.5)


@pytest.fixture(scope='module')
def backends():
    return {'whenet': load_head_pose_estimator(media.WHENET),
            'face_mesh': load_head_pose_estimator(media.FACE_MESH)}


def _one_face(centerface, image, near_x=None):
    faces = centerface.detect(image)
    assert len(faces) >= 1
    k = 0 if near_x is None else int(np.argmin(np.abs(faces.xyxy[:, ::2].mean(1) - near_x)))
    return faces.take([k])


def test_the_whenet_file_is_read_as_whenet(backends):
    assert isinstance(backends['whenet'], WhenetHeadPose)
    assert backends['whenet'].mirror_from_yaw_deg == 0.0     # every face, in one call


def test_whenet_crops_the_box_widened_and_heightened_as_upstream():
    image = np.zeros((480, 640, 3), np.uint8)
    image[100:200, 300:400] = (0, 0, 255)                      # a red box, 100 x 100
    crop = whenet_crop(image, np.array([300, 100, 400, 200], np.float32))
    assert crop.shape == (224, 224, 3) and crop.dtype == np.float32
    # 140 wide (20 px each side), 120 high (10 px each side): red spans 100/140 of the width
    red_columns = np.flatnonzero(crop[112, :, 0] > 127)
    assert len(red_columns) == pytest.approx(224 * 100 / 140, abs=2)
    red_rows = np.flatnonzero(crop[:, 112, 0] > 127)
    assert len(red_rows) == pytest.approx(224 * 100 / 120, abs=2)


@pytest.mark.parametrize('load', [media.astronaut, media.grace_hopper])
def test_whenet_reads_frontal_faces_in_mutual_gaze(centerface, backends, load):
    image = load()
    pose = backends['whenet'].estimate(image, _one_face(centerface, image))[0]
    assert max(abs(pose.yaw), abs(pose.pitch), abs(pose.roll)) < 10, pose
    assert is_mutual_gaze(pose, 10.0)


def test_whenet_reads_the_profiles_side_on(centerface, backends):
    # the cameraman looks toward the image's right (to his left, so yaw < 0) and down into
    # his camera; zidane.jpg's man on the left is turned further still, past the face mesh
    cameraman = media.cameraman()
    profile = backends['whenet'].estimate(cameraman, _one_face(centerface, cameraman))[0]
    assert profile.yaw < -40 and profile.pitch < -10, profile
    assert not is_mutual_gaze(profile, 10.0)
    zidane = media.zidane()
    turned = backends['whenet'].estimate(zidane, _one_face(centerface, zidane, near_x=0))[0]
    assert turned.yaw < -50, turned


@pytest.mark.parametrize('load', [media.astronaut, media.cameraman, media.zidane])
def test_the_mirror_pass_reads_a_mirror_image_as_the_mirrored_pose(centerface, backends, load):
    """Each crop and its mirror image in one batch: on the mirrored photo the two swap, so
    the averaged pose is the mirrored one (up to the crop's pixel rounding)."""
    image = load()
    face = _one_face(centerface, image, near_x=0)
    width = image.shape[1]
    mirror_face = FaceBoxes(np.array([[width - face.xyxy[0, 2], face.xyxy[0, 1],
                                       width - face.xyxy[0, 0], face.xyxy[0, 3]]], np.float32),
                            face.confidence)
    pose = backends['whenet'].estimate(image, face)[0]
    of_mirror = backends['whenet'].estimate(media.mirrored(image), mirror_face)[0]
    assert (of_mirror.yaw, of_mirror.pitch, of_mirror.roll) == pytest.approx(
        (-pose.yaw, pose.pitch, -pose.roll), abs=1.0)


def test_the_mirror_pass_is_one_inference_call_of_every_crop_and_its_mirror(centerface, backends):
    estimator = backends['whenet']
    image = media.zidane()
    faces = centerface.detect(image)
    with recorded_inputs(estimator) as calls:
        estimator.estimate(image, faces)
    [batch] = calls
    assert len(batch) == 2 * len(faces)
    np.testing.assert_array_equal(batch[len(faces):], batch[:len(faces), :, ::-1])


@pytest.mark.parametrize('tilt_deg', [30, -30])
def test_the_face_mesh_reads_a_turned_face_tilted_on_screen_as_the_convention_composes(
        centerface, backends, tilt_deg):
    """The cameraman (turned 45 deg, looking down), tilted on screen about the camera's axis
    after his own turn: his axes are the tilt times his upright axes. Read in the convention,
    the mesh's angles are 5 and 6 deg of rotation from that; read in the previous order they
    would be 15 and 10 deg."""
    image = media.cameraman()
    upright_face = _one_face(centerface, image)
    upright = backends['face_mesh'].estimate(image, upright_face)[0]
    centre = upright_face.xyxy[0, ::2].mean(), upright_face.xyxy[0, 1::2].mean()
    # media.rotated turns counter-clockwise on screen: a negative tilt about the optical z
    tilted_image = media.rotated(image, -tilt_deg, centre)
    tilted = backends['face_mesh'].estimate(tilted_image, _one_face(centerface, tilted_image))[0]
    expected = pose_from_axes(_turn('z', tilt_deg) @ axes_from_pose(upright))
    assert geodesic_error_deg(tilted, expected) < 7.0, (upright, tilted, expected)


@pytest.mark.parametrize('load', [media.astronaut, media.grace_hopper])
@pytest.mark.parametrize('tilt_deg', [0, 30, -30])
def test_the_backends_agree_on_real_faces_tilted(centerface, backends, load, tilt_deg):
    image = load()
    face = _one_face(centerface, image)
    centre = face.xyxy[0, ::2].mean(), face.xyxy[0, 1::2].mean()
    tilted = media.rotated(image, -tilt_deg, centre)
    face = _one_face(centerface, tilted)
    whenet, face_mesh = (backends[name].estimate(tilted, face)[0]
                         for name in ('whenet', 'face_mesh'))
    assert geodesic_error_deg(whenet, face_mesh) < 10.0, (whenet, face_mesh)
    for pose in (whenet, face_mesh):
        assert pose.roll == pytest.approx(tilt_deg, abs=8.0), pose


def _previous_order(pose: HeadPose) -> HeadPose:
    """The angles read as the node composed them before: R = Ry(yaw) Rx(-pitch) Rz(roll) on
    the head's axes in the optical frame."""
    axes = _turn('y', pose.yaw) @ _turn('x', -pose.pitch) @ _turn('z', pose.roll)
    return pose_from_axes(axes)


@pytest.mark.skipif(not (headpose_dev.DATA / 'poses.csv').is_file(),
                    reason=f'the labelled faces are not at {headpose_dev.DATA}')
def test_whenet_on_real_labelled_faces_is_in_the_documented_convention(centerface, backends):
    """The faces of ../shared/data/headpose_dev beyond 60 deg of yaw (AFLW2000-3D labels,
    6DRepNet's convention; scripts/bench headpose measures every band): WHENet's angles read
    in the documented order are 10 deg of rotation from the labels on average, in the
    previous order 20."""
    readings = []
    for file, label, centre, _ill in headpose_dev.labelled_faces():
        if abs(label.yaw) < 60:
            continue
        image = cv2.imread(str(headpose_dev.DATA / file))
        faces = centerface.detect(image)
        if len(faces):
            readings.append((label, backends['whenet'].estimate(
                image, headpose_dev.nearest_face(faces, centre))[0]))
    assert len(readings) >= 40
    documented = np.mean([geodesic_error_deg(pose, label) for label, pose in readings])
    previous = np.mean([geodesic_error_deg(_previous_order(pose), label)
                        for label, pose in readings])
    assert documented < 12.0 and previous > documented + 5.0, (documented, previous)


# --- the default: the face mesh, then WHENet on turned faces ----------------------------------

def test_turned_faces_go_to_the_second_model_and_frontal_ones_stay(centerface, backends):
    default = TurnedFaces(backends['face_mesh'], backends['whenet'], 20.0, turned_every=1)
    for image in (media.astronaut(), media.cameraman(), media.zidane()):
        faces = centerface.detect(image)
        first = backends['face_mesh'].estimate(image, faces)
        second = backends['whenet'].estimate(image, faces)
        for pose, mesh, whenet in zip(default.estimate(image, faces), first, second):
            turned = math.isnan(mesh.yaw) or abs(mesh.yaw) >= 20.0
            expected = whenet if turned else mesh   # WHENet's on a batch of its own here
            assert (pose.yaw, pose.pitch, pose.roll) == pytest.approx(
                (expected.yaw, expected.pitch, expected.roll), abs=1e-3)
    # zidane.jpg: the mesh reads no face for the man turned away; WHENet gives him a pose
    faces = centerface.detect(media.zidane())
    turned_man = int(np.argmin(faces.xyxy[:, 0]))
    assert default.estimate(media.zidane(), faces)[turned_man].yaw < -50


def test_a_turned_face_is_read_by_the_second_model_every_other_frame(centerface, backends):
    default = TurnedFaces(backends['face_mesh'], backends['whenet'], 20.0, turned_every=2)
    image = media.cameraman()
    faces = centerface.detect(image)
    with recorded_inputs(backends['whenet']) as calls:
        poses = [default.estimate(image, faces)[0] for _ in range(4)]
        # the face moved away: its box no longer overlaps, so it is read at once
        moved = FaceBoxes(faces.xyxy + np.float32([200, 0, 200, 0]), faces.confidence)
        default.estimate(np.roll(image, 200, axis=1), moved)
    assert len(calls) == 3                    # frames 1 and 3, then the moved face
    assert poses[1] == poses[0] and poses[3] == poses[2]
    assert poses[0].yaw < -40


def test_the_mirror_pass_from_a_yaw_reads_only_the_faces_turned_that_far_again(centerface):
    """zidane.jpg: Zidane frontal, the man beside him turned far: from 45 deg only the turned
    man's mirror image is read, in a second call, and only his pose changes."""
    plain = load_head_pose_estimator(media.WHENET, mirror_from_yaw_deg=None)
    from_45 = load_head_pose_estimator(media.WHENET, mirror_from_yaw_deg=45.0)
    every = load_head_pose_estimator(media.WHENET, mirror_from_yaw_deg=0.0)
    image = media.zidane()
    faces = centerface.detect(image)
    with recorded_inputs(from_45) as batches:
        poses = from_45.estimate(image, faces)
    alone, both_ways = plain.estimate(image, faces), every.estimate(image, faces)
    turned = [abs(pose.yaw) >= 45.0 for pose in alone]
    assert [len(batch) for batch in batches] == [len(faces), sum(turned)]
    assert 0 < sum(turned) < len(faces)
    for pose, single, averaged, far in zip(poses, alone, both_ways, turned):
        expected = averaged if far else single
        assert (pose.yaw, pose.pitch, pose.roll) == pytest.approx(
            (expected.yaw, expected.pitch, expected.roll), abs=1e-3)
