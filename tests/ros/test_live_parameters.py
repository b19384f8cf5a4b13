"""Parameters at run time: a live one is checked and applied, a read-only one is refused.

First the mechanism on a node in this process (dec_common.parameters), then the vision node
as a process driven by Humble's own `ros2 param` (../shared/tools/ros2-humble).
"""

import os
import signal
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from sensor_msgs.msg import Image
from std_msgs.msg import Float32

from conftest import log_text, needs_ros2_cli, wait_for
from ros2_cli import ros2_on_node
from dec_bags.camera_feed import CameraFeed
from dec_common.core.parameter_spec import ParameterSpec
from dec_common.parameters import declare_parameters, watch_live_parameters
from dec_interfaces.msg import PersonDetection
from speech_feed import CLEAR_SNR_DB, AudioFeed, scene, start_node
from person_detection import topics as person_topics
from speech_event import topics as speech_topics

TABLE = (
    ParameterSpec('threshold', 0.5, 'A live threshold.', minimum=0.0, maximum=1.0, live=True),
    ParameterSpec('mode', 'fast', 'A live choice.', choices=('fast', 'slow'), live=True),
    ParameterSpec('model', 'a.onnx', 'Read once.'),
)


@pytest.fixture
def watched(ros):
    config = declare_parameters(ros.node, TABLE)
    applied = []

    def apply(proposed, changes):
        if proposed.mode == 'slow' and proposed.threshold > 0.8:
            raise ValueError('slow mode needs threshold <= 0.8')
        applied.append(dict(changes))

    watch_live_parameters(ros.node, TABLE, config, apply)
    return ros.node, config, applied


def _set(node, name, value):
    return node.set_parameters([Parameter(name, value=value)])[0]


def test_a_live_parameter_is_applied(watched):
    node, config, applied = watched
    assert _set(node, 'threshold', 0.7).successful
    assert config.threshold == 0.7 and node.get_parameter('threshold').value == 0.7
    assert applied == [{'threshold': 0.7}]


def test_a_value_outside_the_choices_or_refused_by_the_node_changes_nothing(watched):
    node, config, applied = watched
    result = _set(node, 'mode', 'medium')
    assert not result.successful and "'mode' = 'medium' is not one of" in result.reason
    assert _set(node, 'threshold', 0.9).successful
    result = _set(node, 'mode', 'slow')
    assert not result.successful and 'slow mode needs threshold' in result.reason
    assert config.mode == 'fast' and node.get_parameter('mode').value == 'fast'
    assert applied == [{'threshold': 0.9}]


def test_a_read_only_parameter_is_refused(watched):
    node, config, applied = watched
    result = _set(node, 'model', 'b.onnx')
    assert not result.successful and 'read-only' in result.reason
    assert config.model == 'a.onnx' and applied == []
    assert node.describe_parameter('model').read_only
    assert not node.describe_parameter('threshold').read_only


def _ros2_param(*args):
    result = ros2_on_node(['param', *args, '--no-daemon', '--spin-time', '1'])
    return result.stdout + result.stderr


@needs_ros2_cli
def test_ros2_param_changes_person_detection_while_it_runs(ros, process_runner):
    """`ros2 param set` as a user types it: the threshold and class list take effect on the
    next frames, those the detector skips too (at detectionInterval 10 nine in ten are the
    tracker's predictions), verboseMode starts the debug images, bad values and read-only
    parameters are refused with the reason, and `describe` says which is which."""
    answers, debug = [], []
    ros.node.create_subscription(PersonDetection, person_topics.DATA,
                                 lambda m: answers.append((time.monotonic(), m)), 50)
    ros.node.create_subscription(Image, person_topics.DEBUG, debug.append, 5)
    node = process_runner(['ros2', 'run', 'person_detection', 'person_detection', '--ros-args',
                           '-p', 'camera:=bag', '-p', 'detectionInterval:=10'],
                          name='person_detection')
    wait_for(lambda: node.poll() is not None or 'ready:' in log_text(node), 60,
             what='person_detection to be ready')
    feed = CameraFeed(ros.node)
    try:
        def people_since(moment):
            return [len(m.class_names) for t, m in answers if t > moment]
        wait_for(lambda: any(people_since(0)), 60, what='people detected')

        assert 'successful' in _ros2_param('set', '/person_detection', 'targetClasses',
                                           '[dog]')
        changed = time.monotonic()
        wait_for(lambda: len(people_since(changed)) >= 3, 30, what='answers after the change')
        assert not any(people_since(changed)), 'people still reported with targetClasses [dog]'

        assert 'successful' in _ros2_param('set', '/person_detection', 'targetClasses',
                                           '[person]')
        assert 'successful' in _ros2_param('set', '/person_detection', 'verboseMode', 'true')
        restored = time.monotonic()
        wait_for(lambda: any(people_since(restored)), 30, what='people detected again')
        wait_for(lambda: debug, 30, what='a debug image once verboseMode is true')

        assert 'successful' in _ros2_param('set', '/person_detection',
                                           'confidenceThreshold', '0.99')
        high = time.monotonic()
        wait_for(lambda: len(people_since(high)) >= 3, 30, what='answers at threshold 0.99')
        assert not any(people_since(high)), 'detections above a 0.99 threshold'
        assert 'Double value is: 0.99' in _ros2_param('get', '/person_detection',
                                                      'confidenceThreshold')

        refused = _ros2_param('set', '/person_detection', 'confidenceThreshold', '7.0')
        assert 'Setting parameter failed' in refused and 'Max: 1.0' in refused
        unknown = _ros2_param('set', '/person_detection', 'targetClasses', '[unicorn]')
        assert "parameter 'targetClasses': unknown class name(s) ['unicorn']" in unknown
        read_only = _ros2_param('set', '/person_detection', 'modelFile', 'other.onnx')
        assert 'read-only parameter: modelFile' in read_only
        described = _ros2_param('describe', '/person_detection', 'modelFile',
                                'confidenceThreshold')
        model_part, threshold_part = described.split('Parameter name: confidenceThreshold')
        assert 'Read only: true' in model_part and 'Read at start-up only.' in model_part
        assert 'Read only' not in threshold_part and 'Max value: 1.0' in threshold_part
        assert 'Can be set at run time.' in threshold_part
    finally:
        feed.close()
    assert node.poll() is None, log_text(node)
    os.killpg(node.pid, signal.SIGINT)   # as Ctrl-C does: ros2 run and the node both get it
    assert node.wait(timeout=20) == 0, log_text(node)
    assert 'parameter targetClasses set to' in log_text(node)



@needs_ros2_cli
def test_ros2_param_changes_the_speech_vad_thresholds_while_it_runs(ros, process_runner):
    """speech_recognition's VAD thresholds are live, checked against each other as at
    start-up; an RMS gate at full scale then keeps every chunk from the VAD."""
    probabilities = []
    ros.node.create_subscription(Float32, speech_topics.VAD_PROBABILITY,
                                 lambda m: probabilities.append((time.monotonic(), m.data)), 500)
    node = start_node(process_runner, ros)
    feed = AudioFeed(ros)
    speech = scene('please follow me to the kitchen', 3.0, snr_db=CLEAR_SNR_DB)

    def heard_since(moment):
        return [p for t, p in probabilities if t > moment]
    feed.play(speech, speed=4.0)
    wait_for(lambda: max(heard_since(0), default=0) > 0.7, 30, what='speech heard')

    refused = _ros2_param('set', '/speech_recognition', 'speech_threshold', '0.2')
    assert "'neg_threshold' = 0.35 is above 'speech_threshold' = 0.2" in refused
    assert 'Double value is: 0.7' in _ros2_param('get', '/speech_recognition',
                                                 'speech_threshold')
    assert 'successful' in _ros2_param('set', '/speech_recognition', 'intensity_threshold',
                                       '1.0')
    gated = time.monotonic()
    feed.play(speech, speed=4.0)
    wait_for(lambda: len(heard_since(gated)) >= 50, 30, what='probabilities after the change')
    assert max(heard_since(gated)) == 0.0, 'the gate at full scale let chunks to the VAD'
    read_only = _ros2_param('set', '/speech_recognition', 'min_silence_duration_ms', '800')
    assert 'read-only parameter: min_silence_duration_ms' in read_only
    os.killpg(node.pid, signal.SIGINT)
    assert node.wait(timeout=20) == 0, log_text(node)


@needs_ros2_cli
def test_ros2_param_switches_where_face_detection_looks_while_it_runs(ros, process_runner):
    """faceSearchArea is live: with person_detection beside it, `persons` reads regions
    (counted on /diagnostics), `frame` the whole frame from the next frames on; a value that
    is not a choice is refused naming the choices."""
    health = []
    ros.node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda m: health.extend({v.key: v.value for v in s.values} for s in m.status
                                if s.name == 'face_detection'), 20)
    nodes = [process_runner(['ros2', 'run', package, package, '--ros-args', '-p',
                             'camera:=bag'], name=package)
             for package in ('person_detection', 'face_detection')]
    for node in nodes:
        wait_for(lambda: node.poll() is not None or 'ready:' in log_text(node), 60,
                 what='both vision nodes to be ready')
    feed = CameraFeed(ros.node)

    def in_regions():
        return int(health[-1]['frames_searched_in_regions']) if health else 0

    def published():
        return int(health[-1]['published']) if health else 0
    try:
        wait_for(lambda: in_regions() >= 3, 60, what='frames searched in regions')
        described = _ros2_param('describe', '/face_detection', 'faceSearchArea')
        assert 'One of: persons, frame.' in described and 'Read only' not in described
        refused = _ros2_param('set', '/face_detection', 'faceSearchArea', 'people')
        assert "'faceSearchArea' = 'people' is not one of 'persons', 'frame'" in refused
        assert 'successful' in _ros2_param('set', '/face_detection', 'faceSearchArea', 'frame')
        # from the second diagnostics after the change (1 s apart) on, no frame in regions
        reports = len(health)
        wait_for(lambda: len(health) >= reports + 2, 30, what='diagnostics after the change')
        switched_at, counted_at = published(), in_regions()
        wait_for(lambda: published() >= switched_at + 10, 60, what='frames after the change')
        assert in_regions() == counted_at, 'regions still read with faceSearchArea frame'
        assert 'String value is: frame' in _ros2_param('get', '/face_detection',
                                                       'faceSearchArea')
    finally:
        feed.close()
    for node in nodes:
        assert node.poll() is None, log_text(node)
        os.killpg(node.pid, signal.SIGINT)
        assert node.wait(timeout=20) == 0, log_text(node)
