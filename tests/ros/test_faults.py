"""Faults while the vision nodes run as processes: the camera stalling and resuming, a flood
of corrupt frames, person_detection killed and restarted under a running face_detection.
Nothing may crash, and every problem must be named in the log.

Frames are published from here at about 10 fps (the still_people scene: three people, two
frontal faces) with the wall-clock stamp of each publication.
"""

import math
import signal
import time

import pytest

from conftest import log_text, wait_for
from dec_bags.camera_feed import CameraFeed
from dec_bags.processes import default_params_file, executable_path
from dec_bags.replay import is_ready
from dec_interfaces.msg import FaceDetection, PersonDetection
from face_detection import topics as face_topics
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics


def _command(name, *ros_args):
    spec = NODES[name]
    return [executable_path(spec), '--ros-args', '--params-file', default_params_file(spec),
            *ros_args]


@pytest.fixture
def received(ros):
    """Messages arriving on the vision outputs, with their arrival time."""
    messages = {'person': [], 'face': []}
    ros.node.create_subscription(PersonDetection, person_topics.DATA,
                                 lambda m: messages['person'].append((time.monotonic(), m)), 50)
    ros.node.create_subscription(FaceDetection, face_topics.DATA,
                                 lambda m: messages['face'].append((time.monotonic(), m)), 50)
    return messages


def _since(messages, moment):
    return [m for t, m in messages if t > moment]


def _start(process_runner, ros, name, *ros_args):
    process = process_runner(_command(name, *ros_args), name=name)
    wait_for(lambda: process.poll() is not None or is_ready(ros.node, NODES[name]), 60,
             what=f'{name} to be ready')
    assert process.poll() is None, log_text(process)
    return process


def test_camera_stall_is_reported_and_frames_resume(ros, process_runner, received):
    person = _start(process_runner, ros, 'person_detection', '-p', 'imageTimeout:=1.0')
    feed = CameraFeed(ros.node)
    try:
        wait_for(lambda: len(received['person']) >= 3, 30, what='answers before the stall')
        feed.paused.set()
        wait_for(lambda: 'no colour image on /camera/color/image_raw' in log_text(person), 10,
                 what='the image-timeout warning')
        feed.paused.clear()
        resumed = time.monotonic()
        wait_for(lambda: len(_since(received['person'], resumed)) >= 3, 30,
                 what='answers after the stall')
    finally:
        feed.close()
    assert person.poll() is None
    person.send_signal(signal.SIGINT)
    assert person.wait(timeout=15) == 0


def test_a_flood_of_corrupt_frames_is_named_once_per_period_and_survived(
        ros, process_runner, received):
    person = _start(process_runner, ros, 'person_detection', '-p', 'useCompressed:=true')
    feed = CameraFeed(ros.node, compressed=True)
    try:
        wait_for(lambda: received['person'], 30, what='answers to good frames')
        feed.corrupt = True
        wait_for(lambda: 'does not decode' in log_text(person), 10, what='the warning')
        wait_for(lambda: 'more like this' in log_text(person), 20,
                 what='the count of warnings held back')
        feed.corrupt = False
        recovered = time.monotonic()
        wait_for(lambda: len(_since(received['person'], recovered)) >= 3, 30,
                 what='answers after the flood')
    finally:
        feed.close()
    log = log_text(person)
    # the flood was ~10 frames a second, the warning at most one per 5 s
    assert log.count('does not decode') <= 6
    person.send_signal(signal.SIGINT)
    assert person.wait(timeout=15) == 0


def test_faces_keep_flowing_while_person_detection_is_down_and_ids_return(
        ros, process_runner, received):
    face = _start(process_runner, ros, 'face_detection')
    person = _start(process_runner, ros, 'person_detection')
    feed = CameraFeed(ros.node)
    try:
        def owned_faces(since):
            return [m for m in _since(received['face'], since)
                    if any(pid for pid in m.person_label_id)]
        wait_for(lambda: owned_faces(0), 60, what='faces tied to person tracks')
        person.kill()
        person.wait(timeout=10)
        killed = time.monotonic()
        # after objectDetectionTimeout the faces come with ids of their own
        wait_for(lambda: [m for m in _since(received['face'], killed + 1.5)
                          if m.face_label_id and not any(m.person_label_id)], 30,
                 what='faces without person tracks while person_detection is down')
        person = _start(process_runner, ros, 'person_detection')
        restarted = time.monotonic()
        wait_for(lambda: owned_faces(restarted), 60,
                 what='faces tied to the new person tracks')
    finally:
        feed.close()
    assert face.poll() is None, log_text(face)
    face.send_signal(signal.SIGINT)
    assert face.wait(timeout=15) == 0


def _people(messages):
    return [m for m in messages if 'person' in m.class_names]


def _depth_known(msg):
    return all(c.z > 0 and math.isfinite(p.z) for c, p in zip(msg.centroids, msg.positions))


def _depth_unknown(msg):
    return all(c.z == 0 and math.isnan(p.z) for c, p in zip(msg.centroids, msg.positions))


@pytest.mark.parametrize('compressed', [False, True], ids=['raw', 'compressed'])
def test_colour_without_any_depth_topic_is_still_detected(
        ros, process_runner, received, compressed):
    """A camera or bag with colour only (no depth publisher): detections at once, z 0 and
    NaN positions, and a warning naming the missing depth topic."""
    person = _start(process_runner, ros, 'person_detection', '-p',
                    f'useCompressed:={str(compressed).lower()}')
    feed = CameraFeed(ros.node, compressed=compressed, with_depth=False)
    try:
        wait_for(lambda: len(_people(_since(received['person'], 0))) >= 3, 30,
                 what='detections without depth')
    finally:
        feed.close()
    assert all(_depth_unknown(m) for m in _people(_since(received['person'], 0)))
    depth_topic = '/camera/aligned_depth_to_color/image_raw' + (
        '/compressedDepth' if compressed else '')
    wait_for(lambda: f'no depth image on {depth_topic} for' in log_text(person), 10,
             what='the warning naming the depth topic')
    person.send_signal(signal.SIGINT)
    assert person.wait(timeout=15) == 0


def test_depth_that_stops_and_resumes_and_stamps_that_never_pair(
        ros, process_runner, received):
    person = _start(process_runner, ros, 'person_detection')
    feed = CameraFeed(ros.node)
    try:
        wait_for(lambda: _people(_since(received['person'], 0)), 30, what='detections')
        assert all(_depth_known(m) for m in _people(_since(received['person'], 0)))
        feed.depth_paused.set()
        stopped = time.monotonic()
        wait_for(lambda: [m for m in _people(_since(received['person'], stopped))
                          if _depth_unknown(m)], 30, what='detections once depth stopped')
        assert 'no depth image on' in log_text(person)
        feed.depth_paused.clear()
        resumed = time.monotonic()
        wait_for(lambda: [m for m in _people(_since(received['person'], resumed))
                          if _depth_known(m)], 30, what='depth back in the detections')
        feed.depth_offset_ns = 2 * 10**9     # 2 s apart: beyond RealSense's 0.1 s slop
        wait_for(lambda: 'none pair: the newest are 2.000 s apart, more than the slop of '
                 '0.1 s' in log_text(person), 20, what='the warning that nothing pairs')
    finally:
        feed.close()
    assert person.poll() is None, log_text(person)
    person.send_signal(signal.SIGINT)
    assert person.wait(timeout=15) == 0
