"""The face models' functional core: detectors, head pose, mutual gaze, model file errors.

CenterFace and the face mesh run on photos from installed packages; GoldYOLO and
SixDRepNet360 (the robot's models, not obtainable here) run as stand-in graphs with their
exact signatures (dec_bags/face_media.py).
"""

import math

import cv2
import numpy as np
import pytest

from dec_bags import face_media as media
from dec_common.core.onnx_sessions import ModelLoadError
from face_detection.core.centerface_detector import CenterFaceDetector
from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.face_crops import eye_line_angle_deg, square_crop
from face_detection.core.face_detector import load_face_detector
from face_detection.core.face_mesh_head_pose import (CROP_MARGIN, CROP_SIZE, TURNED_YAW_DEG,
                                                FaceMeshHeadPose, combined_pose,
                                                pose_from_mesh)
from face_detection.core.goldyolo_detector import GoldYoloDetector
from face_detection.core.head_pose import HeadPose, axes_from_pose, is_mutual_gaze, pose_from_axes
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from face_detection.core.landmark_head_pose import (LANDMARK_MODEL, LANDMARK_PITCH_OFFSET_DEG,
                                               pose_from_landmarks)
from face_detection.core.sixdrepnet_head_pose import SixDRepNetHeadPose
from recorded_inputs import recorded_inputs

CONFIDENCE = 0.5
# face centre (x, y) and a width range, read off each photo by eye
PHOTO_FACES = {
    'astronaut': (media.astronaut, (226, 118), (60, 130)),
    'grace_hopper': (media.grace_hopper, (266, 234), (120, 230)),
    'cameraman': (media.cameraman, (230, 158), (35, 90)),
}


@pytest.fixture(scope='module')
def centerface():
    return load_face_detector(media.CENTERFACE, CONFIDENCE)


@pytest.fixture(scope='module')
def face_mesh():
    return load_head_pose_estimator(media.FACE_MESH)


@pytest.fixture(scope='module')
def photo_poses(centerface, face_mesh):
    """The head pose of an image's single face."""
    def pose(image):
        faces = centerface.detect(image)
        assert len(faces) == 1
        return face_mesh.estimate(image, faces)[0]
    return pose


# --- CenterFace ------------------------------------------------------------------------------

def test_the_centerface_file_is_read_as_centerface(centerface):
    assert isinstance(centerface, CenterFaceDetector)


@pytest.mark.parametrize('name', PHOTO_FACES)
def test_centerface_finds_the_one_face_on_each_photo(centerface, name):
    load, (centre_x, centre_y), (min_width, max_width) = PHOTO_FACES[name]
    faces = centerface.detect(load())
    assert len(faces) == 1
    x1, y1, x2, y2 = faces.xyxy[0]
    assert abs((x1 + x2) / 2 - centre_x) < 20 and abs((y1 + y2) / 2 - centre_y) < 25
    assert min_width < x2 - x1 < max_width and 1.0 < (y2 - y1) / (x2 - x1) < 1.8
    assert CONFIDENCE <= faces.confidence[0] <= 1.0
    eyes, mouth = faces.landmarks[0, :2], faces.landmarks[0, 3:]
    assert np.all((faces.landmarks >= [x1, y1]) & (faces.landmarks <= [x2, y2]))
    assert eyes[:, 1].max() < mouth[:, 1].min()


def test_centerface_lists_the_image_left_eye_first(centerface):
    landmarks = centerface.detect(media.astronaut()).landmarks[0]
    assert landmarks[0, 0] < landmarks[2, 0] < landmarks[1, 0]   # eye, nose, eye
    assert landmarks[3, 0] < landmarks[4, 0]                      # mouth corners


def test_centerface_maps_boxes_back_from_a_scaled_down_input(centerface):
    image = media.astronaut()
    large = np.repeat(np.repeat(image, 2, axis=0), 2, axis=1)   # 1024 x 1024 -> 640 inside
    assert centerface.input_tensor(large)[0].shape == (1, 3, 640, 640)
    small_box, large_box = centerface.detect(image).xyxy[0], centerface.detect(large).xyxy[0]
    np.testing.assert_allclose(large_box, 2 * small_box, atol=0.04 * (large_box[2] - large_box[0]))


def test_centerface_pads_to_multiples_of_32_without_moving_the_image(centerface):
    image = media.astronaut()[:450, :500]
    tensor, scale = centerface.input_tensor(image)
    assert tensor.shape == (1, 3, 480, 512) and scale == 1.0
    np.testing.assert_array_equal(tensor[0, 0, :450, :500], image[:, :, 2])   # R first
    assert not tensor[0, :, 450:].any() and not tensor[0, :, :, 500:].any()
    np.testing.assert_allclose(centerface.detect(image).xyxy[0],
                               centerface.detect(media.astronaut()).xyxy[0], atol=2.0)


def test_centerface_finds_small_faces_and_leaves_non_faces(centerface):
    for first in (0, 50):
        faces = centerface.detect(media.lfw_mosaic(faces=True, first=first))
        cells = {tuple(cell) for cell in media.lfw_cell_of(faces.xyxy)}
        assert len(cells) >= 48, f'faces {first}-{first + 49}: {len(cells)} of 50 found'
        assert len(faces) <= len(cells) + 2
        assert len(centerface.detect(media.lfw_mosaic(faces=False, first=first))) <= 1


def test_centerface_keeps_only_faces_above_its_threshold():
    strict = load_face_detector(media.CENTERFACE, confidence_threshold=0.99)
    assert len(strict.detect(media.astronaut())) == 0


def test_centerface_answers_an_image_without_faces_with_nothing(centerface):
    faces = centerface.detect(np.full((480, 640, 3), 127, np.uint8))
    assert len(faces) == 0 and faces.xyxy.shape == (0, 4)


# --- GoldYOLO (stand-in graph) ---------------------------------------------------------------

@pytest.fixture(scope='module')
def goldyolo(tmp_path_factory):
    path = media.goldyolo_stand_in(tmp_path_factory.mktemp('models') / 'goldyolo.onnx')
    return load_face_detector(path, CONFIDENCE)


def _red(height, width):
    image = np.zeros((height, width, 3), np.uint8)
    image[:, :, 2] = 255
    return image


def test_the_goldyolo_layout_is_read_as_goldyolo(goldyolo):
    assert isinstance(goldyolo, GoldYoloDetector)


def test_goldyolo_reads_rgb_in_0_to_1_and_decodes_its_rows(goldyolo):
    faces = goldyolo.detect(_red(480, 640))
    # rows by falling score: the red probe (1.0), the fixed 0.95 and 0.9; the blue probe (0.0)
    # is below the threshold
    np.testing.assert_allclose(faces.confidence, [1.0, 0.95, 0.9])
    np.testing.assert_allclose(faces.xyxy, [[100, 50, 300, 250], [600, 400, 640, 480],
                                            [10, 10, 50, 50]])
    assert faces.landmarks is None


def test_goldyolo_maps_boxes_back_from_a_scaled_input(goldyolo):
    faces = goldyolo.detect(_red(960, 1280))
    np.testing.assert_allclose(faces.xyxy[0], [200, 100, 600, 500])


def test_goldyolo_letterboxes_other_aspect_ratios(goldyolo):
    image = np.zeros((640, 640, 3), np.uint8)
    tensor, scale = goldyolo.input_tensor(image)
    assert tensor.shape == (1, 3, 480, 640) and scale == 0.75
    assert not tensor[0, :, :, :480].any()
    np.testing.assert_allclose(tensor[0, :, :, 480:], 114 / 255, rtol=1e-6)
    # the probe at input (320, 240) sees image pixel (427, 320): make that red
    image[300:340, 400:450, 2] = 255
    faces = goldyolo.detect(image)
    np.testing.assert_allclose(faces.xyxy[0], np.array([100, 50, 300, 250]) / 0.75, rtol=1e-5)
    assert faces.confidence[0] == pytest.approx(1.0)


# --- head pose: conventions and the gaze rule --------------------------------------------------

def test_mutual_gaze_needs_every_angle_within_the_threshold():
    assert is_mutual_gaze(HeadPose(10.0, -10.0, 10.0), 10.0)
    for pose in (HeadPose(10.5, 0, 0), HeadPose(0, -10.5, 0), HeadPose(0, 0, 10.5)):
        assert not is_mutual_gaze(pose, 10.0)
    assert not is_mutual_gaze(HeadPose.unknown(), 90.0)


# --- head pose: face mesh ---------------------------------------------------------------------

def test_the_face_mesh_file_is_read_as_the_face_mesh(face_mesh):
    assert isinstance(face_mesh, FaceMeshHeadPose)


@pytest.mark.parametrize('load', [media.astronaut, media.grace_hopper])
def test_frontal_faces_read_near_zero_and_are_in_mutual_gaze(photo_poses, load):
    for image in (load(), media.mirrored(load())):
        pose = photo_poses(image)
        # the astronaut looks a little down: -6.5 deg with pitch calibrated on LFW
        assert max(abs(pose.yaw), abs(pose.roll)) < 6 and abs(pose.pitch) < 8, pose
        assert is_mutual_gaze(pose, 10.0)


# the cameraman's profile: WHENet's, in test_head_pose_convention.py (the default reads it)
@pytest.mark.parametrize('load', [media.astronaut, media.grace_hopper])
def test_mirrored_photos_read_opposite_yaw_and_roll_and_the_same_pitch(photo_poses, load):
    pose, mirror = photo_poses(load()), photo_poses(media.mirrored(load()))
    assert abs(pose.yaw + mirror.yaw) < 5, (pose, mirror)
    assert abs(pose.roll + mirror.roll) < 6, (pose, mirror)
    assert abs(pose.pitch - mirror.pitch) < 5, (pose, mirror)


def test_a_profile_reads_a_large_yaw_that_mirroring_flips(photo_poses):
    # the cameraman looks toward the image's right (turned to his left, so yaw < 0) and down
    # into his camera: the mesh reads (-43, -34, 28) in the 6DRepNet order, its mirror image
    # 53 from the landmarks (the default composition gives such faces to WHENet)
    profile = photo_poses(media.cameraman())
    mirror = photo_poses(media.mirrored(media.cameraman()))
    assert profile.yaw < -40 and mirror.yaw > 40
    assert not is_mutual_gaze(profile, 10.0) and not is_mutual_gaze(mirror, 10.0)


def test_a_face_turned_beyond_the_mesh_gets_a_pose_from_its_landmarks(centerface, face_mesh):
    # zidane.jpg: the man on the left turns far toward the image's right (to his left, so
    # yaw < 0); the mesh reads no face in his crop, the previous default gave him no pose
    for image, sign in ((media.zidane(), -1), (media.mirrored(media.zidane()), 1)):
        faces = centerface.detect(image)
        assert len(faces) == 2
        # on the left of the photo, on the right of its mirror image
        turned_man = int(np.argmin(-sign * faces.xyxy[:, 0]))
        crop = square_crop(image, faces.xyxy[turned_man], CROP_MARGIN, CROP_SIZE,
                           eye_line_angle_deg(faces.landmarks[turned_man]))
        assert face_mesh.mesh_in_image(crop) is None
        pose = face_mesh.estimate(image, faces)[turned_man]
        # the fit's yaw; its pitch and roll that far round are poor (-37 and 43 deg against
        # WHENet's -16 and 23), which is why the default gives such faces to WHENet
        assert 50 < sign * pose.yaw < 80, pose
        assert not is_mutual_gaze(pose, 10.0)


@pytest.mark.parametrize('load, centre', [(media.astronaut, (226, 118)),
                                          (media.grace_hopper, (266, 234))])
def test_roll_follows_a_rotation_of_the_face(photo_poses, load, centre):
    upright = photo_poses(load())
    for degrees in (20, -20, 45):
        # counter-clockwise on screen is negative roll
        turned = photo_poses(media.rotated(load(), degrees, centre))
        assert turned.roll - upright.roll == pytest.approx(-degrees, abs=5)
        assert abs(turned.yaw) < 6
        assert not is_mutual_gaze(turned, 10.0)


@pytest.mark.parametrize('load', [media.astronaut, media.grace_hopper])
def test_a_face_re_rendered_turned_reads_the_side_it_was_turned_to(centerface, face_mesh, load):
    image = load()
    faces = centerface.detect(image)
    crop = square_crop(image, faces.xyxy[0], CROP_MARGIN, CROP_SIZE,
                       eye_line_angle_deg(faces.landmarks[0]))
    mesh = face_mesh.mesh_in_image(crop)
    for turn in (45, -45):
        view = media.turned_view(image, mesh, turn)
        (pose,) = face_mesh.estimate(view, centerface.detect(view))
        # the models read about half of such a turn (only the face's texture turns)
        assert np.sign(pose.yaw) == np.sign(turn) and abs(pose.yaw) > 10, (turn, pose)
        assert not is_mutual_gaze(pose, 10.0)


@pytest.mark.parametrize('upscale', [4, 2])
def test_lfw_faces_read_the_pitch_whenet_reads(centerface, face_mesh, upscale):
    # the pitch offset makes headpose_dev's near-frontal faces (AFLW2000-3D labels) read level
    # on average; LFW's faces, found by a frontal detector, then read WHENet's mean pitch
    # (WHENet was trained on that convention's labels), at 100 px and at 50 px
    whenet = load_head_pose_estimator(media.WHENET, mirror_from_yaw_deg=None)
    means = []
    for estimator in (face_mesh, whenet):
        poses = []
        for first in (0, 50):
            image = media.lfw_mosaic(faces=True, first=first, upscale=upscale)
            poses += estimator.estimate(image, centerface.detect(image))
        angles = np.array([[pose.yaw, pose.pitch, pose.roll] for pose in poses])
        assert len(angles) >= 98 and np.isnan(angles[:, 0]).sum() <= 2
        means.append(np.nanmean(angles, axis=0))
    (mesh_yaw, mesh_pitch, mesh_roll), (_, whenet_pitch, _) = means
    assert abs(mesh_pitch - whenet_pitch) < 1.5, (mesh_pitch, whenet_pitch)
    assert abs(mesh_yaw) < 5 and abs(mesh_roll) < 5


def test_the_pose_ignores_the_jaw(face_mesh, centerface):
    """An open mouth moves the chin, the lower face outline and the lips; the pose is read
    from rigid landmarks only, so it does not move with speech."""
    image = media.astronaut()
    faces = centerface.detect(image)
    crop = square_crop(image, faces.xyxy[0], CROP_MARGIN, CROP_SIZE,
                       eye_line_angle_deg(faces.landmarks[0]))
    mesh = face_mesh.mesh_in_image(crop)
    speaking = mesh.copy()
    below_nose = mesh[:, 1] > mesh[2, 1] + 2.0            # image y grows downward
    # the jaw drops: everything below the nose stretches down by 30 %
    speaking[below_nose, 1] += 0.3 * (mesh[below_nose, 1] - mesh[2, 1])
    closed, opened = pose_from_mesh(mesh), pose_from_mesh(speaking)
    assert below_nose.sum() > 100
    assert (opened.yaw, opened.pitch, opened.roll) == pytest.approx(
        (closed.yaw, closed.pitch, closed.roll), abs=1e-9)


# --- head pose: CenterFace's five landmarks, and when they stand in for the mesh ------------

def _landmarks_of(pose: HeadPose, scale: float = 80.0, centre=(320.0, 240.0)) -> np.ndarray:
    """The landmark model seen in that pose (weak perspective), in image pixels."""
    levelling = cv2.Rodrigues(np.array([math.radians(LANDMARK_PITCH_OFFSET_DEG), 0, 0]))[0]
    turned = LANDMARK_MODEL @ (axes_from_pose(pose) @ levelling.T).T
    return scale * turned[:, :2] + centre


@pytest.mark.parametrize('yaw', [-75, -40, 0, 30, 70])
def test_the_landmark_fit_recovers_the_pose_it_was_made_from(yaw):
    truth = HeadPose(float(yaw), 12.0, -8.0)
    pose = pose_from_landmarks(_landmarks_of(truth))
    assert (pose.yaw, pose.pitch, pose.roll) == pytest.approx(
        (truth.yaw, truth.pitch, truth.roll), abs=0.5)


def test_landmarks_on_one_point_give_no_pose():
    assert math.isnan(pose_from_landmarks(np.full((5, 2), 100.0)).yaw)


def test_the_landmarks_stand_in_only_beyond_the_mesh_range():
    frontal, turned = HeadPose(5.0, -3.0, 2.0), HeadPose(-65.0, 10.0, 4.0)
    turned_landmarks, frontal_landmarks = _landmarks_of(turned), _landmarks_of(frontal)
    # the mesh within its range: its pose, whatever the landmarks say
    assert combined_pose(frontal, turned_landmarks) == frontal
    # the mesh saturated short of the landmarks, same side: their yaw, its pitch and roll
    saturated = HeadPose(-50.0, -20.0, 3.0)
    mixed = combined_pose(saturated, turned_landmarks)
    assert mixed.yaw == pytest.approx(-65.0, abs=0.5)
    assert (mixed.pitch, mixed.roll) == (-20.0, 3.0)
    # ... but not when they disagree on the side
    assert combined_pose(HeadPose(50.0, 0.0, 0.0), turned_landmarks).yaw == 50.0
    # no mesh: the landmarks' pose if they see a turned face, else nothing is known
    alone = combined_pose(None, turned_landmarks)
    assert (alone.yaw, alone.pitch, alone.roll) == pytest.approx((-65.0, 10.0, 4.0), abs=0.5)
    assert abs(alone.yaw) >= TURNED_YAW_DEG
    assert math.isnan(combined_pose(None, frontal_landmarks).yaw)
    assert math.isnan(combined_pose(None, None).yaw)


def test_a_crop_without_a_face_has_an_unknown_pose(face_mesh):
    blank = np.full((480, 640, 3), 127, np.uint8)
    faces = FaceBoxes(np.array([[200, 150, 300, 280]], np.float32), np.array([0.9], np.float32))
    (pose,) = face_mesh.estimate(blank, faces)
    assert math.isnan(pose.yaw) and not is_mutual_gaze(pose, 90.0)


# --- head pose: SixDRepNet360 (stand-in graph: each channel's mean in place of the angles) ----

@pytest.fixture(scope='module')
def sixdrepnet(tmp_path_factory):
    """The stand-in without the mirror pass: each answer is its one crop's."""
    path = media.sixdrepnet_stand_in(tmp_path_factory.mktemp('models') / 'sixdrepnet.onnx')
    return load_head_pose_estimator(path, mirror_from_yaw_deg=None)


def _imagenet(red, green, blue):
    """What the stand-in answers for a crop with these mean RGB values in 0..1."""
    mean, std = np.array([0.485, 0.456, 0.406]), np.array([0.229, 0.224, 0.225])
    return tuple((np.array([red, green, blue]) - mean) / std)


def test_the_sixdrepnet_layout_is_read_as_sixdrepnet(sixdrepnet):
    assert isinstance(sixdrepnet, SixDRepNetHeadPose)


def test_sixdrepnet_gets_each_face_as_a_normalised_rgb_crop_of_the_grown_box(sixdrepnet):
    image = np.zeros((480, 640, 3), np.uint8)
    image[:, :] = (255, 0, 0)                         # blue everywhere (BGR)
    image[100:200, 100:200] = (0, 0, 255)             # a red face, 100 x 100
    image[300:400, 400:500] = (0, 255, 0)             # a green one
    faces = FaceBoxes(np.array([[100, 100, 200, 200], [400, 300, 500, 400]], np.float32),
                      np.array([0.9, 0.8], np.float32))
    red_face, green_face = sixdrepnet.estimate(image, faces)
    # the crop is the box grown 1.2 times: 120 x 120, of which 100 x 100 are red
    red_share = (100 / 120) ** 2
    assert (red_face.yaw, red_face.pitch, red_face.roll) == pytest.approx(
        _imagenet(red_share, 0.0, 1 - red_share), abs=0.03)
    green_share = (100 / 120) ** 2
    assert (green_face.yaw, green_face.pitch, green_face.roll) == pytest.approx(
        _imagenet(0.0, green_share, 1 - green_share), abs=0.03)


def test_sixdrepnet_clips_the_crop_at_the_image_border(sixdrepnet):
    image = np.zeros((480, 640, 3), np.uint8)
    image[:, :] = (0, 0, 255)
    faces = FaceBoxes(np.array([[0, 0, 60, 60], [600, 440, 640, 480]], np.float32),
                      np.array([0.9, 0.9], np.float32))
    for pose in sixdrepnet.estimate(image, faces):
        assert (pose.yaw, pose.pitch, pose.roll) == pytest.approx(_imagenet(1, 0, 0), abs=1e-3)


def test_sixdrepnet_mirror_pass_batches_every_crop_with_its_mirror(tmp_path):
    path = media.sixdrepnet_stand_in(tmp_path / 'sixdrepnet.onnx')
    estimator = load_head_pose_estimator(path)
    assert estimator.mirror_from_yaw_deg == 0.0
    image = media.astronaut()
    faces = FaceBoxes(np.array([[100, 100, 200, 220], [300, 50, 420, 200]], np.float32),
                      np.array([0.9, 0.8], np.float32))
    with recorded_inputs(estimator) as batches:
        poses = estimator.estimate(image, faces)
    [batch] = batches
    assert len(batch) == 4
    np.testing.assert_array_equal(batch[2:], batch[:2, :, :, ::-1])
    # the stand-in answers channel means, the same on a mirror image: yaw and roll cancel
    for pose in poses:
        assert pose.yaw == pytest.approx(0.0, abs=1e-5) and pose.roll == pytest.approx(0.0, abs=1e-5)


def test_sixdrepnet_with_no_faces_runs_nothing(sixdrepnet):
    assert sixdrepnet.estimate(media.astronaut(), FaceBoxes.empty()) == []


# --- model files ------------------------------------------------------------------------------

def test_a_missing_default_model_says_how_to_provision_it(tmp_path):
    missing = tmp_path / 'face_detection_centerface.onnx'
    with pytest.raises(ModelLoadError, match='not found') as error:
        load_face_detector(missing, CONFIDENCE)
    assert str(missing) in str(error.value)
    assert 'scripts/models/provision.py --only face_detection_centerface' in str(error.value)


def test_a_truncated_model_fails_clearly(tmp_path):
    truncated = tmp_path / 'face_detection_face_mesh.onnx'
    truncated.write_bytes(media.FACE_MESH.read_bytes()[:200_000])
    with pytest.raises(ModelLoadError, match='corrupt or truncated') as error:
        load_head_pose_estimator(truncated)
    assert str(truncated) in str(error.value) and 'scripts/setup.sh' in str(error.value)


def test_a_missing_robot_model_points_at_the_readme(tmp_path):
    with pytest.raises(ModelLoadError, match="robot's own models") as error:
        load_head_pose_estimator(tmp_path / 'face_detection_sixdrepnet360.onnx')
    assert 'face_detection/README.md' in str(error.value)


def test_a_model_of_another_kind_is_refused_by_name(tmp_path):
    other = media.identity_graph(tmp_path / 'other.onnx')
    with pytest.raises(ModelLoadError, match='not a face detector'):
        load_face_detector(other, CONFIDENCE)
    with pytest.raises(ModelLoadError, match='not a head-pose model'):
        load_head_pose_estimator(other)
    with pytest.raises(ModelLoadError, match='not a head-pose model'):
        load_head_pose_estimator(media.CENTERFACE)


def test_axes_from_pose_inverts_pose_from_axes():
    pose = HeadPose(25.0, -12.0, 33.0)
    axes = axes_from_pose(pose)
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-12)
    again = pose_from_axes(axes)
    assert (again.yaw, again.pitch, again.roll) == pytest.approx((25.0, -12.0, 33.0))
