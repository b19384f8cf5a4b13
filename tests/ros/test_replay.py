"""scripts/replay: nodes started as processes, a bag played, outputs recorded, clean exit."""

import subprocess

import numpy as np
from rosbags.highlevel import AnyReader

from bag_factory import write_image_bag
from conftest import WORKSPACE
from dec_bags.typestore import typestore
from speech_event import topics as speech_topics

REPLAY = WORKSPACE / 'scripts' / 'replay'


def replay(*args, timeout=120, env=None):
    return subprocess.run([str(REPLAY), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env)


def read_bag(path):
    """{topic: [deserialised message, ...]} in log-time order."""
    messages = {}
    with AnyReader([path], default_typestore=typestore()) as reader:
        for connection, _time, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                reader.deserialize(raw, connection.msgtype))
    return messages


def test_replay_records_what_it_played_and_stops_the_nodes(tmp_path):
    write_image_bag(tmp_path / 'in', frames=15)
    result = replay('--bag', tmp_path / 'in', '--out', tmp_path / 'out',
                    '--nodes', 'person_detection,speech_localization', '--record-inputs')
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'nodes ready: person_detection, speech_localization' in result.stdout
    played = read_bag(tmp_path / 'in')['/camera/color/image_raw']
    recorded = read_bag(tmp_path / 'out')['/camera/color/image_raw']
    assert len(recorded) == len(played) == 15
    for sent, got in zip(played, recorded):
        assert (got.header.stamp.sec, got.header.stamp.nanosec) == \
            (sent.header.stamp.sec, sent.header.stamp.nanosec)
        assert np.array_equal(got.data, sent.data)
    for name in ('person_detection', 'speech_localization'):
        log = (tmp_path / 'out.logs' / f'{name}.log').read_text()
        assert 'shutting down' in log


def test_replay_fails_clearly_when_a_node_cannot_start(tmp_path):
    write_image_bag(tmp_path / 'in', frames=2)
    params = tmp_path / 'bad.yaml'
    params.write_text('person_detection:\n  ros__parameters:\n    confidenceThreshold: 2.0\n')
    result = replay('--bag', tmp_path / 'in', '--out', tmp_path / 'out',
                    '--nodes', 'person_detection', '--params-file', params)
    assert result.returncode == 1
    assert 'person_detection exited with code 1 during start-up' in result.stderr
    assert "'confidenceThreshold'" in result.stderr     # the node's own message, from its log


def test_replay_rejects_bad_arguments(tmp_path):
    result = replay('--bag', tmp_path / 'missing', '--out', tmp_path / 'out')
    assert result.returncode == 2 and 'does not exist' in result.stderr
    write_image_bag(tmp_path / 'in', frames=1)
    result = replay('--bag', tmp_path / 'in', '--out', tmp_path / 'out', '--nodes', 'nobody')
    assert result.returncode == 2 and "unknown node(s) nobody" in result.stderr


def test_generate_play_record_round_trip(tmp_path):
    """A generated RGB-D (raw and compressed) and audio bag comes back unchanged."""
    from dec_bags.generate import SCENARIOS, write_bag
    inputs = {}
    for name in ('still_people', 'noise_only'):
        bag = write_bag(SCENARIOS[name](), tmp_path, compressed=True)
        result = replay('--bag', bag, '--out', tmp_path / f'{name}_out', '--nodes',
                        'speech_localization', '--record-inputs')
        assert result.returncode == 0, result.stdout + result.stderr
        played, recorded = read_bag(bag), read_bag(tmp_path / f'{name}_out')
        inputs.update(played)
        for topic, messages in played.items():
            assert len(recorded[topic]) == len(messages), topic
            for sent, got in zip(messages, recorded[topic]):
                assert _equal(sent, got), topic
    assert {'/camera/color/image_raw', '/camera/aligned_depth_to_color/image_raw',
            '/camera/color/image_raw/compressed', '/camera/color/camera_info',
            '/camera/aligned_depth_to_color/image_raw/compressedDepth',
            speech_topics.MICROPHONE} <= set(inputs)


def _equal(a, b):
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    if hasattr(a, '__dataclass_fields__'):
        return all(_equal(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__
                   if not f.isupper())
    return a == b
