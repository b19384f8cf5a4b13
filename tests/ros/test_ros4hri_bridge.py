"""The optional ROS4HRI (REP-155) output: its functional core (ids, regions of interest, the
face/body/person records, per-id topic bookkeeping, face and gaze frames), its parameter
file, and the ros4hri_bridge node as a process behind person_detection and face_detection on
the replayed still_people scene."""

import json
import subprocess
from dataclasses import astuple
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

import face_test_bags as bags
from appearing_topics import AppearingTopicsRecorder
from conftest import WORKSPACE, log_text, wait_for
from dec_bags import rgbd_scene
from dec_bags.generate import BagScenario, write_bag
from dec_bags.processes import default_params_file, executable_path
from dec_bags.replay import is_ready
from face_detection import topics as face_topics
from hri_bridge import topics
from hri_bridge.core import rep155_ids
from hri_bridge.core.face_frames import face_and_gaze_frames, face_rotation, quaternion
from hri_bridge.core.hri_records import bodies_from, faces_from, persons_from
from hri_bridge.core.id_registry import IdRegistry
from hri_bridge.core.normalized_roi import normalized_roi
from hri_bridge.hri_bridge_parameters import PARAMETERS
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics

NAN = float('nan')


# --- regions of interest -------------------------------------------------------------------

def test_a_box_becomes_its_corners_over_the_image_size():
    roi = normalized_roi(320.0, 120.0, 64.0, 80.0, 0.9, 640, 480)
    assert astuple(roi) == pytest.approx((0.45, 80 / 480, 0.55, 160 / 480, 0.9))


def test_a_box_over_the_border_is_cut_at_the_border():
    roi = normalized_roi(10.0, 470.0, 60.0, 40.0, 1.2, 640, 480)
    assert (roi.xmin, roi.ymax, roi.confidence) == (0.0, 1.0, 1.0)
    assert roi.xmax == pytest.approx(40.0 / 640) and roi.ymin == pytest.approx(450.0 / 480)


def test_an_unknown_image_size_is_refused():
    with pytest.raises(ValueError, match='0x480'):
        normalized_roi(10.0, 10.0, 5.0, 5.0, 0.5, 0, 480)


# --- ids -----------------------------------------------------------------------------------

def test_ids_keep_the_stack_ids_behind_one_prefix_per_kind():
    assert (rep155_ids.face_id('3'), rep155_ids.body_id('3'), rep155_ids.person_id('3')) == \
        ('f3', 'b3', 'p3')
    assert rep155_ids.is_valid_topic_token('f1000001')
    assert not rep155_ids.is_valid_topic_token('f1/2')
    assert not rep155_ids.is_valid_topic_token('')


# --- records from the stack's messages -----------------------------------------------------

def _point(x, y, z=0.0):
    return SimpleNamespace(x=x, y=y, z=z)


def _faces_message(*faces):
    """faces: (face id, person id, centre, size, position, (yaw, pitch, roll))."""
    return SimpleNamespace(
        face_label_id=[f[0] for f in faces], person_label_id=[f[1] for f in faces],
        centroids=[_point(*f[2]) for f in faces], width=[f[3][0] for f in faces],
        height=[f[3][1] for f in faces], confidences=[0.8 for _ in faces],
        positions=[_point(*f[4]) for f in faces], yaw=[f[5][0] for f in faces],
        pitch=[f[5][1] for f in faces], roll=[f[5][2] for f in faces])


def _persons_message(*tracks):
    """tracks: (track id, class name, centre, size)."""
    return SimpleNamespace(
        header=SimpleNamespace(stamp=SimpleNamespace(sec=1, nanosec=0), frame_id='camera'),
        person_label_id=[t[0] for t in tracks], class_names=[t[1] for t in tracks],
        class_ids=[0 for _ in tracks], centroids=[_point(*t[2]) for t in tracks],
        width=[t[3][0] for t in tracks], height=[t[3][1] for t in tracks],
        confidences=[0.7 for _ in tracks], positions=[_point(NAN, NAN, NAN) for _ in tracks])


def test_faces_bodies_and_persons_from_the_stack_messages():
    faces = faces_from(_faces_message(
        ('4', '4', (100.0, 60.0), (40.0, 50.0), (0.1, -0.2, 1.5), (0.0, 0.0, 0.0)),
        ('1000002', '', (500.0, 80.0), (30.0, 30.0), (NAN, NAN, NAN), (NAN, NAN, NAN))),
        (640, 480))
    bodies = bodies_from(_persons_message(
        ('4', 'person', (110.0, 200.0), (120.0, 360.0)),
        ('5', 'person', (300.0, 240.0), (100.0, 300.0)),
        ('6', 'chair', (400.0, 400.0), (80.0, 80.0))), (640, 480))
    assert [f.id for f in faces] == ['f4', 'f1000002']
    assert astuple(faces[0].roi) == pytest.approx((80 / 640, 35 / 480, 120 / 640, 85 / 480,
                                                    0.8))
    assert faces[0].frames is not None and faces[1].frames is None
    assert [f.body_id for f in faces] == ['b4', '']
    assert [b.id for b in bodies] == ['b4', 'b5']   # no body for the chair
    assert astuple(bodies[1].roi) == pytest.approx((250 / 640, 90 / 480, 350 / 640, 390 / 480,
                                                     0.7))
    persons = persons_from(bodies, faces)
    assert [(p.id, p.face_id, p.body_id) for p in persons] == [
        ('p4', 'f4', 'b4'), ('p5', '', 'b5'), ('p1000002', 'f1000002', '')]


def test_a_face_whose_track_is_not_among_the_bodies_is_a_person_of_its_own():
    # face_detection matched track 9, the latest person message no longer has it
    faces = faces_from(_faces_message(
        ('9', '9', (100.0, 60.0), (40.0, 50.0), (0.0, 0.0, 1.0), (0.0, 0.0, 0.0))), (640, 480))
    persons = persons_from((), faces)
    assert [(p.id, p.face_id, p.body_id) for p in persons] == [('p9', 'f9', '')]


# --- per-id topic bookkeeping --------------------------------------------------------------

def test_ids_get_topics_when_they_appear_and_lose_them_after_the_grace():
    registry = IdRegistry(grace_s=1.0)
    assert registry.update(['f1', 'f2'], 0.0) == (['f1', 'f2'], [])
    assert registry.update(['f1'], 0.5) == ([], [])        # f2 missed once: kept
    assert registry.update(['f1', 'f3'], 1.2) == (['f3'], ['f2'])
    assert registry.ids == ['f1', 'f3']
    assert registry.update([], 3.0) == ([], ['f1', 'f3'])


def test_without_grace_an_absent_id_loses_its_topics_at_once():
    registry = IdRegistry(grace_s=0.0)
    registry.update(['b1'], 0.0)
    assert registry.update([], 0.01) == ([], ['b1'])


# --- face and gaze frames ------------------------------------------------------------------

def _matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_a_face_looking_into_the_camera_faces_it_with_its_scalp_up():
    axes = face_rotation(0.0, 0.0, 0.0)
    assert axes[:, 0] == pytest.approx([0, 0, -1])   # x: out of the face, to the camera
    assert axes[:, 2] == pytest.approx([0, -1, 0])   # z: up, -y in the optical frame
    assert axes[:, 1] == pytest.approx([1, 0, 0])    # y: the person's left, image right


@pytest.mark.parametrize('pose, axis, component, sign', [
    ((30.0, 0.0, 0.0), 0, 0, -1),   # turned to their right: x towards the image's left
    ((0.0, 20.0, 0.0), 0, 1, -1),   # looking up: x towards the image's top
    ((0.0, 0.0, 25.0), 2, 0, +1),   # tilted clockwise in the image: scalp to the right
])
def test_the_head_pose_turns_the_face_frame_as_face_detection_means_it(pose, axis,
                                                                        component, sign):
    axes = face_rotation(*pose)
    assert np.sign(axes[component, axis]) == sign
    assert np.linalg.det(axes) == pytest.approx(1.0)


def test_frames_are_quaternions_of_the_face_axes_and_the_gaze_looks_along_the_face_x():
    face, gaze = face_and_gaze_frames((0.2, -0.1, 1.4), 15.0, -10.0, 5.0)
    assert face.translation == gaze.translation == pytest.approx((0.2, -0.1, 1.4))
    assert _matrix(face.rotation) == pytest.approx(face_rotation(15.0, -10.0, 5.0), abs=1e-9)
    face_axes, gaze_axes = _matrix(face.rotation), _matrix(gaze.rotation)
    assert gaze_axes[:, 2] == pytest.approx(face_axes[:, 0])    # z along the gaze
    assert gaze_axes[:, 1] == pytest.approx(-face_axes[:, 2])   # y down
    assert face_and_gaze_frames((0.2, -0.1, NAN), 15.0, -10.0, 5.0) is None
    assert face_and_gaze_frames((0.2, -0.1, 1.4), NAN, NAN, NAN) is None


def test_quaternions_of_half_turns_are_exact():
    for axes in (np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]),
                 np.diag([-1.0, -1.0, 1.0])):
        assert _matrix(quaternion(axes)) == pytest.approx(axes, abs=1e-12)


# --- the parameter file --------------------------------------------------------------------

def test_the_yaml_mirrors_the_parameter_table():
    path = WORKSPACE / 'hri_bridge' / 'config' / 'hri_bridge_configuration.yaml'
    values = yaml.safe_load(path.read_text())['ros4hri_bridge']['ros__parameters']
    assert list(values) == [spec.name for spec in PARAMETERS]
    for spec in PARAMETERS:
        assert type(values[spec.name]) is type(spec.default), spec.name
        spec.check(values[spec.name])


def test_the_bridge_is_registered_but_not_started_by_default():
    from launch_all.core.nodes import DEFAULT_NODES
    assert 'ros4hri_bridge' in NODES and 'ros4hri_bridge' not in DEFAULT_NODES


# --- the node behind person_detection and face_detection, on a replayed scene --------------

def humans_recorder(node):
    """Every /humans/ topic, subscribed as it appears."""
    from hri_msgs.msg import IdsList, NormalizedRegionOfInterest2D
    from std_msgs.msg import Bool, String
    return AppearingTopicsRecorder(
        node, lambda topic: topic.startswith('/humans/'),
        {'hri_msgs/msg/NormalizedRegionOfInterest2D': NormalizedRegionOfInterest2D,
         'hri_msgs/msg/IdsList': IdsList, 'std_msgs/msg/String': String,
         'std_msgs/msg/Bool': Bool})


def _stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _expected_roi(centre, width, height, size):
    return pytest.approx([(centre.x - width / 2) / size[0], (centre.y - height / 2) / size[1],
                          (centre.x + width / 2) / size[0], (centre.y + height / 2) / size[1]],
                         abs=1e-5)


def _corners(roi):
    return [roi.xmin, roi.ymin, roi.xmax, roi.ymax]


def test_still_people_through_the_stack_and_the_bridge(tmp_path, ros, process_runner):
    # 30 frames: the answers last long enough for DDS discovery to join the bridge to the
    # nodes the replay starts (seen taking over a second on a loaded machine); the detection
    # topics are transient local, so a late match still brings the earlier answers
    bag = write_bag(BagScenario('still_people', video=rgbd_scene.still_people(n_frames=30)),
                    tmp_path)
    truth = json.loads(bag.with_name(bag.name + '.truth.json').read_text())
    size = (truth['video']['intrinsics']['width'], truth['video']['intrinsics']['height'])
    bridge_spec = NODES['ros4hri_bridge']
    # no grace: an id's topics go with the first message without it
    no_grace = tmp_path / 'no_grace.yaml'
    no_grace.write_text('ros4hri_bridge:\n  ros__parameters:\n    lostIdGrace: 0.0\n')
    recorder = humans_recorder(ros.node)
    # the bridge runs beyond the replay, so that what it leaves in the graph can be seen
    bridge = process_runner([executable_path(bridge_spec), '--ros-args', '--params-file',
                             default_params_file(bridge_spec), '--params-file', no_grace],
                            name='ros4hri_bridge')
    try:
        wait_for(lambda: bridge.poll() is not None or is_ready(ros.node, bridge_spec), 60,
                 what='ros4hri_bridge subscribing to its inputs')
        assert bridge.poll() is None, log_text(bridge)
        command = [WORKSPACE / 'scripts' / 'replay', '--bag', bag, '--out', tmp_path / 'out',
                   '--nodes', 'person_detection,face_detection', '--lockstep']
        for name in ('person_detection', 'face_detection'):
            command += ['--params-file', default_params_file(NODES[name])]
        result = subprocess.run([str(c) for c in command], capture_output=True, text=True,
                                timeout=300)
        assert result.returncode == 0, result.stdout + result.stderr
        recorded = bags.read_messages(tmp_path / 'out')
        last_faces = recorded[face_topics.DATA][-1]
        last_persons = recorded[person_topics.DATA][-1]
        wait_for(lambda: any(_stamp_ns(m) == _stamp_ns(last_faces)
                             for m in recorder.received(topics.FACES_TRACKED)), 30,
                 what='the bridge answering the last face message')
        # per-id topics: those of the last ids are there, those of ids gone are destroyed
        last_face_ids = {'f' + label for label in last_faces.face_label_id}
        roi_topics = [t for t in recorder.topics() if t.endswith('/roi')]
        gone = [t for t in roi_topics if t.split('/')[3] not in last_face_ids
                and t.startswith('/humans/faces/')]
        assert all(recorder.published(topics.face_roi(f)) for f in last_face_ids)
        wait_for(lambda: not any(recorder.published(t) for t in gone), 30,
                 what=f'the topics of the ids gone, {gone}, destroyed')
    finally:
        per_id = recorder.close()
    faces_by_stamp = {_stamp_ns(m): m for m in recorded[face_topics.DATA]}
    persons_by_stamp = {_stamp_ns(m): m for m in recorded[person_topics.DATA]}
    faces_tracked = per_id[topics.FACES_TRACKED]
    # the bridge answers every face message it gets with that message's face ids
    for tracked in faces_tracked:
        faces = faces_by_stamp[_stamp_ns(tracked)]
        assert tracked.header.frame_id == faces.header.frame_id
        assert tracked.ids == sorted('f' + label for label in faces.face_label_id)
        assert len(tracked.ids) == 3
    for tracked in per_id[topics.BODIES_TRACKED]:
        persons = persons_by_stamp[_stamp_ns(tracked)]
        assert tracked.ids == sorted('b' + track for track, name in
                                     zip(persons.person_label_id, persons.class_names)
                                     if name == 'person')
    # every face and body roi is the stack's box over the image size, at its frame's stamp;
    # the last frame's are all there (an id's first ones may go out before this test's
    # subscription has joined its new topic)
    _check_rois(per_id, faces_by_stamp, 'f', topics.face_roi, size)
    assert all(_stamp_ns(last_faces) in {_stamp_ns(r) for r in per_id[topics.face_roi('f' + label)]}
               for label in last_faces.face_label_id)
    _check_rois(per_id, persons_by_stamp, 'b', topics.body_roi, size)
    assert len(last_persons.person_label_id) >= 2
    assert all(_stamp_ns(last_persons) in {_stamp_ns(r) for r in per_id[topics.body_roi('b' + t)]}
               for t in last_persons.person_label_id)
    # persons: a face that face_detection gave to a track is that track's person's face; a
    # face without a track is a person of its own, with no body
    owned = [(label, owner) for label, owner in
             zip(last_faces.face_label_id, last_faces.person_label_id) if owner]
    assert len(owned) >= 2     # the two frontal people
    persons_tracked = per_id[topics.PERSONS_TRACKED][-1].ids
    for label, owner in zip(last_faces.face_label_id, last_faces.person_label_id):
        person = 'p' + (owner or label)
        assert person in persons_tracked
        assert [m.data for m in per_id[topics.person_face_id(person)]][-1] == 'f' + label
        assert [m.data for m in per_id[topics.person_body_id(person)]][-1] == \
            ('b' + owner if owner else '')
        assert [m.data for m in per_id[topics.person_anonymous(person)]] == [True]


def _check_rois(per_id, messages_by_stamp, prefix, roi_topic, size):
    """Every roi received is the box of its id in the stack's message of its stamp."""
    received = 0
    for stamp, message in messages_by_stamp.items():
        for i, stack_id in enumerate(message.person_label_id if prefix == 'b'
                                     else message.face_label_id):
            for roi in per_id.get(roi_topic(prefix + stack_id), []):
                if _stamp_ns(roi) == stamp:
                    assert _corners(roi) == _expected_roi(
                        message.centroids[i], message.width[i], message.height[i], size)
                    assert roi.c == pytest.approx(message.confidences[i])
                    received += 1
    namespace = roi_topic('').rsplit('/', 2)[0] + '/'   # /humans/faces/ or /humans/bodies/
    assert received == sum(len(rois) for topic, rois in per_id.items()
                           if topic.startswith(namespace) and topic.endswith('/roi'))
