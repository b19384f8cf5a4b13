"""Faults while the vision nodes run as processes: the camera stalling and resuming, a flood
of corrupt frames, person_detection killed and restarted under a running face_detection.
Nothing may crash, and every problem must be named in the log.

Frames are published from here at about 10 fps (the still_people scene: three people, two
frontal faces) with the wall-clock stamp of each publication.
"""

import signal
import time

import pytest

from camera_feed import CameraFeed
from conftest import log_text, wait_for
from dec_bags.node_registry import NODES
from dec_bags.processes import default_params_file, executable_path
from dec_bags.replay import is_ready
from dec_interfaces.msg import FaceDetection, PersonDetection


def _command(name, *ros_args):
    spec = NODES[name]
    return [executable_path(spec), '--ros-args', '--params-file', default_params_file(spec),
            *ros_args]


@pytest.fixture
def received(ros):
    """Messages arriving on the vision outputs, with their arrival time."""
    messages = {'person': [], 'face': []}
    ros.node.create_subscription(PersonDetection, '/personDetection/data',
                                 lambda m: messages['person'].append((time.monotonic(), m)), 50)
    ros.node.create_subscription(FaceDetection, '/faceDetection/data',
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
