"""The face_detection node as a process: replayed RGB-D bags in lock-step, with the real
person_detection node or with person detections from the ground truth played beside the
frames; start-up refusing bad configuration by name."""

import json
import math
import subprocess

import numpy as np
import pytest

import face_test_bags as bags
from conftest import WORKSPACE, log_text
from dec_bags.generate import COLOR, SCENARIOS, write_bag
from dec_bags.processes import default_params_file, executable_path
from face_detection import topics as face_topics
from face_detection.core.face_ids import OWN_ID_BASE
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics

REPLAY = WORKSPACE / 'scripts' / 'replay'
FACE_CONFIG = default_params_file(NODES['face_detection'])
PERSON_CONFIG = default_params_file(NODES['person_detection'])
FRONTAL = ('astronaut', 'grace_hopper')


def replay(bag, out, nodes, *params_overrides, lockstep_timeout=10.0):
    """Replay `bag` through `nodes` in lock-step; the recorded messages by topic."""
    params = [FACE_CONFIG, PERSON_CONFIG, *params_overrides]
    command = [REPLAY, '--bag', bag, '--out', out, '--nodes', ','.join(nodes), '--lockstep',
               '--lockstep-timeout', lockstep_timeout]
    for path in params:
        command += ['--params-file', path]
    result = subprocess.run([str(c) for c in command], capture_output=True, text=True,
                            timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    return bags.read_messages(out)


def overrides(tmp_path, **values):
    """A params file for face_detection with these values."""
    path = tmp_path / 'face_overrides.yaml'
    lines = [f'    {name}: {str(value).lower() if isinstance(value, bool) else value}'
             for name, value in values.items()]
    path.write_text('face_detection:\n  ros__parameters:\n' + '\n'.join(lines) + '\n')
    return path


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def faces_of(msg):
    """The faces of one message as dicts, one per face."""
    return [dict(face_id=msg.face_label_id[i], person_id=msg.person_label_id[i],
                 centre=(msg.centroids[i].x, msg.centroids[i].y), depth=msg.centroids[i].z,
                 yaw=msg.yaw[i], pitch=msg.pitch[i], roll=msg.roll[i],
                 gaze=bool(msg.mutual_gaze[i]), confidence=msg.confidences[i],
                 position=(msg.positions[i].x, msg.positions[i].y, msg.positions[i].z))
            for i in range(len(msg.face_label_id))]


def actor_of(face, people):
    """The ground-truth person whose visible box holds the face centre in its upper half."""
    x, y = face['centre']
    for person in people:
        x1, y1, x2, y2 = person['visible_box'] or (0, 0, 0, 0)
        if x1 <= x <= x2 and y1 <= y <= (y1 + y2) / 2:
            return person
    return None


def assert_one_answer_per_frame(recorded, truth):
    answers = recorded[face_topics.DATA]
    assert [stamp_ns(msg) for msg in answers] == [f['stamp_ns'] for f in truth['video']['frames']]
    assert all(msg.header.frame_id == truth['video']['frame_id'] for msg in answers)
    return answers


def read_truth(bag):
    return json.loads(bag.with_name(bag.name + '.truth.json').read_text())


# --- through both nodes --------------------------------------------------------------------

@pytest.mark.parametrize('search_area', ['persons', 'frame'])
def test_faces_gaze_and_owners_on_still_people_through_both_nodes(tmp_path, search_area):
    bag = write_bag(SCENARIOS['still_people'](), tmp_path)
    truth = read_truth(bag)
    # From the first frame on, with the default objectDetectionTimeout: answers that
    # person_detection sends before DDS discovery has joined it to face_detection are kept
    # for it (transient local), and the first frames wait for them (the start-up grace).
    recorded = replay(bag, tmp_path / 'out', ['person_detection', 'face_detection'],
                      overrides(tmp_path, faceSearchArea=search_area))
    answers = assert_one_answer_per_frame(recorded, truth)
    persons = {stamp_ns(msg): msg for msg in recorded[person_topics.DATA]}
    intrinsics = truth['video']['intrinsics']
    associated = 0
    for msg, frame in zip(answers, truth['video']['frames']):
        faces = faces_of(msg)
        assert len(faces) == 3
        for face in faces:
            actor = actor_of(face, frame['people'])
            assert actor is not None, face
            assert face['depth'] == pytest.approx(actor['depth_m'], abs=0.002)
            u, v = face['centre']
            assert face['position'] == pytest.approx(
                ((u - 0.5 - intrinsics['cx']) * actor['depth_m'] / intrinsics['fx'],
                 (v - 0.5 - intrinsics['cy']) * actor['depth_m'] / intrinsics['fy'],
                 actor['depth_m']), abs=0.005)
            assert face['gaze'] == (actor['photo'] in FRONTAL), (actor['photo'], face)
            if actor['photo'] == 'camera':
                assert face['yaw'] < -30
            owner = _containing_person(face, persons[stamp_ns(msg)])
            if owner is None:
                assert int(face['face_id']) > OWN_ID_BASE and face['person_id'] == ''
            else:
                assert face['face_id'] == face['person_id'] == owner
                associated += 1
    # person_detection finds the frontal two in every frame, the first included
    assert associated >= 2 * len(answers)
    last = [msg for msg in recorded['/diagnostics'] if msg.status[0].name == 'face_detection'][-1]
    health = {value.key: value.value for value in last.status[0].values}
    # persons: each frame read only where its three people are (a third of the frame)
    assert health['frames_searched_in_regions'] == (
        str(len(answers)) if search_area == 'persons' else '0')


def _containing_person(face, person_msg):
    x, y = face['centre']
    for index, track_id in enumerate(person_msg.person_label_id):
        centre, w, h = person_msg.centroids[index], person_msg.width[index], person_msg.height[index]
        if abs(x - centre.x) <= w / 2 and centre.y - h / 2 <= y <= centre.y:
            return track_id
    return None


# --- person detections from the ground truth ----------------------------------------------

TRACK_IDS = {'left': '11', 'middle': '12', 'right': '13'}


def test_faces_take_their_persons_ids_until_the_person_data_is_stale(tmp_path):
    actors = bags.still_actors([('left', 'grace_hopper', 120.0, 1.9),
                                ('middle', 'astronaut', 330.0, 2.2),
                                ('right', 'grace_hopper', 520.0, 2.6)], n_frames=11)
    scene = bags.scene_bag(tmp_path, 'three', actors, compressed=True)
    truth = read_truth(scene)
    # person answers for frames 0-5 only: frames 6 and 7 are within 0.15 s of frame 5 and
    # use its answer, frames 8-10 are not
    bag = bags.rewrite(scene, tmp_path / 'three_persons',
                       bags.person_detections(truth, TRACK_IDS, frames=range(6)))
    # from the compressed topics (JPEG colour, compressedDepth)
    recorded = replay(bag, tmp_path / 'out', ['face_detection'],
                      overrides(tmp_path, objectDetectionTimeout=0.15, useCompressed=True))
    answers = assert_one_answer_per_frame(recorded, truth)
    associated, own_ids = [], set()
    for msg, frame in zip(answers, truth['video']['frames']):
        faces = faces_of(msg)
        assert len(faces) == 3
        for face in faces:
            actor = actor_of(face, frame['people'])
            assert face['depth'] == pytest.approx(actor['depth_m'], abs=0.002)
            if face['person_id']:
                assert face['face_id'] == face['person_id'] == TRACK_IDS[actor['id']]
                associated.append(frame['index'])
            else:
                assert int(face['face_id']) > OWN_ID_BASE
                if frame['index'] >= 8:
                    own_ids.add(face['face_id'])
    # the first frame has its answer too: it is played as person_detection publishes it
    assert sorted(set(associated)) == list(range(8))
    assert len(own_ids) == 3   # once stale, the faces keep their own ids from frame to frame


def test_turned_views_and_the_debug_image_without_person_detection(tmp_path, monkeypatch):
    for name, photo in bags.TURNED_PHOTOS.items():
        monkeypatch.setitem(bags.rgbd_scene.PHOTOS, name, photo)
    actors = bags.still_actors([('profile_left', 'camera_mirrored', 150.0, 1.6),
                                ('rotated', 'astronaut_rotated', 460.0, 1.8)], n_frames=3)
    bag = bags.scene_bag(tmp_path, 'turned', actors)
    truth = read_truth(bag)
    recorded = replay(bag, tmp_path / 'out', ['face_detection'],
                      overrides(tmp_path, requirePersonDetection=False, verboseMode=True))
    answers = assert_one_answer_per_frame(recorded, truth)
    for msg, frame in zip(answers, truth['video']['frames']):
        faces = {actor_of(face, frame['people'])['photo']: face for face in faces_of(msg)}
        assert set(faces) == {'camera_mirrored', 'astronaut_rotated'}
        assert faces['camera_mirrored']['yaw'] > 30           # mirrored profile: yaw flips
        assert faces['astronaut_rotated']['roll'] == pytest.approx(-25, abs=7)
        assert not any(face['gaze'] for face in faces.values())
        assert all(face['person_id'] == '' and int(face['face_id']) > OWN_ID_BASE
                   for face in faces.values())
    debug = recorded[face_topics.DEBUG]
    assert [stamp_ns(msg) for msg in debug] == [stamp_ns(msg) for msg in answers]
    assert (debug[0].encoding, debug[0].width, debug[0].height) == ('bgr8', 640, 480)
    played = bags.colour_frames(bag)[0]
    assert not np.array_equal(np.asarray(debug[0].data).reshape(480, 640, 3)[:, :, ::-1],
                              np.asarray(played.data).reshape(480, 640, 3))


# --- bad input and awkward faces -------------------------------------------------------------

def _break_some_colour_frames(topic, index, message):
    """Frame 1: truncated pixel data; frame 2: an encoding the node does not read."""
    if topic != COLOR:
        return message
    if index == 1:
        message.data = message.data[:1000]
    elif index == 2:
        message.encoding = '8UC7'
    return message


def test_bad_frames_border_and_tiny_faces_do_not_stop_the_node(tmp_path):
    actors = bags.still_actors([('cut', 'astronaut', 0.0, 1.8),         # face cut by the border
                                ('near', 'grace_hopper', 330.0, 2.0),
                                ('tiny', 'astronaut', 560.0, 9.0)], n_frames=5)
    scene = bags.scene_bag(tmp_path, 'awkward', actors)
    truth = read_truth(scene)
    bag = bags.rewrite(scene, tmp_path / 'awkward_broken', change=_break_some_colour_frames)
    # requirePersonDetection stays true with no person_detection running: faces get own ids
    recorded = replay(bag, tmp_path / 'out', ['face_detection'], lockstep_timeout=2.0)
    answers = recorded[face_topics.DATA]
    good = [f['stamp_ns'] for f in truth['video']['frames'] if f['index'] not in (1, 2)]
    assert [stamp_ns(msg) for msg in answers] == good
    for msg in answers:
        faces = faces_of(msg)
        assert any(face['gaze'] for face in faces)          # the unbroken frontal face
        for face in faces:
            assert face['person_id'] == '' and int(face['face_id']) > OWN_ID_BASE
            x, y = face['centre']
            assert 0 <= x <= 640 and 0 <= y <= 480
            if math.isnan(face['yaw']):
                assert not face['gaze']
    log = (tmp_path / 'out.logs' / 'face_detection.log').read_text()
    # warnings are throttled: the first bad frame's is in the log, both are counted
    assert 'truncated' in log
    # no person_detection: said once, not at every frame
    assert log.count('no person detections on /personDetection/data within '
                     'objectDetectionTimeout') == 1, log
    health = {value.key: value.value
              for value in recorded['/diagnostics'][-1].status[0].values}
    assert health['bad'] == '2' and health['published'] == str(len(good))
    assert health['frames_without_persons'] == str(len(good))


# --- start-up ---------------------------------------------------------------------------------

@pytest.mark.parametrize('override, named', [
    ('sixdrepnetConfidence:=1.5', 'sixdrepnetConfidence'),
    ('objectDetectionTimeout:=1', 'objectDetectionTimeout'),          # an integer for a float
    ('requirePersonDetection:=maybe', 'requirePersonDetection'),
    ('faceSearchArea:=people', 'faceSearchArea'),                       # not one of the choices
    ('faceDetectorModel:=face_detection_missing.onnx', 'faceDetectorModel'),
    ('headPoseModel:=face_detection_centerface.onnx', 'headPoseModel'),  # not a pose model
    ('turnedHeadPoseModel:=face_detection_missing.onnx', 'turnedHeadPoseModel'),
    ('headPoseMirrorYaw:=200.0', 'headPoseMirrorYaw'),                  # beyond 180
])
def test_bad_configuration_fails_naming_the_parameter(process_runner, override, named):
    spec = NODES['face_detection']
    process = process_runner([executable_path(spec), '--ros-args', '--params-file',
                              FACE_CONFIG, '-p', override], name='face_detection')
    assert process.wait(timeout=60) == 1
    output = log_text(process)
    assert 'start-up failed' in output and f"'{named}'" in output, output

