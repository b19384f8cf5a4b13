"""Every dec_interfaces type crosses between two real processes over DDS unchanged (NaN
fields, which the messages use for unknown values, included)."""

import math
import sys
import threading
from pathlib import Path

import pytest
from geometry_msgs.msg import Point

from conftest import log_text, wait_for
from dec_interfaces.action import SpeechRecognition
from dec_interfaces.msg import (FaceDetection, PersonDetection, SoundDirection,
                                SpeakerUtterance, Utterance)

PEER = Path(__file__).parents[1] / 'peers' / 'interface_peer.py'
NAN = float('nan')


@pytest.fixture
def peer(process_runner):
    return process_runner([sys.executable, PEER], name='interface_peer')


def _person_detection():
    msg = PersonDetection()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_123, 456_789_000
    msg.header.frame_id = 'camera_color_optical_frame'
    msg.person_label_id = ['1', '7']
    msg.class_names = ['person', 'dog']
    msg.class_ids = [0, 16]
    msg.confidences = [0.91, 0.55]
    msg.centroids = [Point(x=320.5, y=240.0, z=1.8), Point(x=10.0, y=400.0, z=0.0)]
    msg.width = [120.0, 60.0]
    msg.height = [300.0, 40.0]
    msg.positions = [Point(x=0.0008, y=0.0, z=1.8), Point(x=NAN, y=NAN, z=NAN)]
    return msg


def _face_detection():
    msg = FaceDetection()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_124, 1
    msg.header.frame_id = 'camera_color_optical_frame'
    msg.face_label_id = ['1', 'f3']
    msg.person_label_id = ['1', '']
    msg.centroids = [Point(x=300.0, y=120.0, z=1.7), Point(x=50.0, y=60.0, z=0.0)]
    msg.width = [40.0, 12.0]
    msg.height = [48.0, 14.0]
    msg.confidences = [0.98, 0.71]
    msg.yaw, msg.pitch, msg.roll = [3.5, -60.0], [-2.0, 10.0], [1.0, 0.0]
    msg.mutual_gaze = [True, False]
    msg.positions = [Point(x=-0.05, y=-0.33, z=1.7), Point(x=NAN, y=NAN, z=NAN)]
    return msg


def _utterance():
    msg = Utterance(text='please follow me')
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_125, 5
    msg.header.frame_id = 'Head'
    msg.start = msg.header.stamp
    msg.end.sec, msg.end.nanosec = 1_700_000_126, 999_999_999
    return msg


def _sound_direction():
    msg = SoundDirection(azimuth=-135.5, confidence=0.42)
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_127, 85_000_000
    msg.header.frame_id = 'Head'
    return msg


def _speaker_utterance():
    """Nobody matched: the NaNs the message documents must cross as NaN."""
    msg = SpeakerUtterance(text='good morning', azimuth=NAN, localization_estimates=0,
                           person_label_id='', person_azimuth=NAN, angular_difference=NAN,
                           candidates=2)
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_128, 7
    msg.header.frame_id = 'Head'
    msg.start = msg.header.stamp
    msg.end.sec = 1_700_000_130
    return msg


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-6)
    if isinstance(a, Point):
        return all(_same(getattr(a, f), getattr(b, f)) for f in 'xyz')
    if hasattr(a, 'get_fields_and_field_types'):
        return all(_same(getattr(a, f), getattr(b, f)) for f in a.get_fields_and_field_types())
    if isinstance(a, (list, tuple)) or hasattr(a, 'tolist'):
        a, b = list(a), list(b)
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize('kind, make', [
    ('person', _person_detection), ('face', _face_detection), ('utterance', _utterance),
    ('sound_direction', _sound_direction), ('speaker', _speaker_utterance)])
def test_message_round_trip(ros, peer, kind, make):
    sent = make()
    received = []
    ros.node.create_subscription(type(sent), f'/rt/{kind}_out', received.append, 10)
    publisher = ros.node.create_publisher(type(sent), f'/rt/{kind}_in', 10)
    wait_for(lambda: publisher.get_subscription_count() > 0
             and ros.node.count_publishers(f'/rt/{kind}_out') > 0,
             30, what=f'the peer to match /rt/{kind}_in (log: {peer.log_path})')

    def publish_until_echoed():
        publisher.publish(sent)
        return received
    wait_for(publish_until_echoed, 20, interval=0.2, what='the echo')
    assert _same(sent, received[0]), f'{sent} != {received[0]}'


def _action_client(ros, peer):
    from rclpy.action import ActionClient
    client = ActionClient(ros.node, SpeechRecognition, '/rt/speech_recognition')
    assert client.wait_for_server(timeout_sec=30), f'no action server; {log_text(peer)}'
    return client


def _wait_future(future, timeout=20):
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(timeout), 'future did not complete'
    return future.result()


def test_action_round_trip(ros, peer):
    client = _action_client(ros, peer)
    feedback = []
    goal = _wait_future(client.send_goal_async(
        SpeechRecognition.Goal(wait=1.5), feedback_callback=lambda f: feedback.append(
            f.feedback.status)))
    assert goal.accepted
    response = _wait_future(goal.get_result_async())
    result = response.result
    assert result.transcription == 'waited 1.5 s'
    assert result.speech_detected is True
    assert result.audio_duration == pytest.approx(3.0)
    assert result.transcription_time == pytest.approx(0.25)
    wait_for(lambda: len(feedback) >= 3, 5, what='feedback')
    assert feedback[:3] == ['waiting', 'speech', 'transcribing']


def test_action_cancel_round_trip(ros, peer):
    from action_msgs.msg import GoalStatus
    client = _action_client(ros, peer)
    feedback = []
    goal = _wait_future(client.send_goal_async(
        SpeechRecognition.Goal(wait=1000.0), feedback_callback=feedback.append))
    wait_for(lambda: len(feedback) >= 4, 10, what='feedback before cancelling')
    _wait_future(goal.cancel_goal_async())
    response = _wait_future(goal.get_result_async())
    assert response.status == GoalStatus.STATUS_CANCELED
    assert response.result.transcription == ''
