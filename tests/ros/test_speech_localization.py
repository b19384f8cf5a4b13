"""The speech_localization node as a process over DDS: replayed bags of speech from all
around (anechoic and reverberant, with each of the fan models: copies per microphone, the
fan inside the head, half of each) and of noise alone, smoothing, and bad audio sent
straight to it."""

import json
import math
import os
import signal
import subprocess
from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from audio_signals import CHANNEL_MAP, CHUNK, FS, PEPPER, interleave, plane_wave, send_until
from conftest import WORKSPACE, log_text, needs_fan_recording, wait_for
from dec_bags import audio_scene
from dec_bags.dds_isolation import spare_domain
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.processes import default_params_file, executable_path
from dec_bags.typestore import typestore
from launch_all.core.nodes import NODES
from speech_event import topics as speech_topics

REPLAY = WORKSPACE / 'scripts' / 'replay'
SPEC = NODES['speech_localization']
OUTPUTS = [topic for topic in SPEC.outputs if topic != '/diagnostics']
HALF_WINDOW_S = 3 * CHUNK / FS          # estimates are stamped at their window's centre
UPDATE_PERIOD_S = 0.5


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    out = tmp_path_factory.mktemp('bags')
    return {name: write_bag(SCENARIOS[name](), out)
            for name in ('speech_azimuths', 'speech_azimuths_reverb',
                         'speech_azimuths_reverb_naoqi', 'speech_azimuths_reverb_in_head',
                         'speech_azimuths_reverb_mixed', 'noise_only', 'noise_only_in_head')}


def replay(bag, out, rate=2.0, env=None, **overrides):
    """Replay `bag` through the node (packaged configuration plus `overrides`) at `rate`, in
    `env` (default: this process's); return the recorded messages by topic and the ground
    truth."""
    params = [default_params_file(SPEC)]
    if overrides:
        params.append(out.parent / f'{out.name}.yaml')
        lines = ''.join(f'    {key}: {str(value).lower()}\n' for key, value in overrides.items())
        params[-1].write_text(f'speech_localization:\n  ros__parameters:\n{lines}')
    command = [REPLAY, '--bag', bag, '--out', out, '--nodes', 'speech_localization',
               '--rate', str(rate), '--settle', '2']
    for path in params:
        command += ['--params-file', path]
    result = subprocess.run(list(map(str, command)), capture_output=True, text=True,
                            timeout=120, env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    messages = {}
    with AnyReader([out], default_typestore=typestore()) as reader:
        for connection, _, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                reader.deserialize(raw, connection.msgtype))
    truth = json.loads((bag.parent / f'{bag.name}.truth.json').read_text())
    return messages, truth


@pytest.fixture(scope='module')
def runs(bags, tmp_path_factory):
    out = tmp_path_factory.mktemp('runs')
    cases = {
        'anechoic': (bags['speech_azimuths'], {}),
        # the smoothing test compares these two window by window: at recorded speed, so
        # that no audio message is lost to a busy machine in either run
        'reverberant': (bags['speech_azimuths_reverb'],
                        {'rate': 1.0, 'enable_smoothing': False}),
        'reverberant_smoothed': (bags['speech_azimuths_reverb'], {'rate': 1.0}),
        # the same audio stamped as naoqi_driver does, with jitter and late bursts
        'reverberant_naoqi': (bags['speech_azimuths_reverb_naoqi'],
                              {'rate': 1.0, 'enable_smoothing': False}),
        # the fan inside the head: plain SRP-PHAT steers at it (issue 24)
        'reverberant_in_head': (bags['speech_azimuths_reverb_in_head'], {}),
        'reverberant_mixed': (bags['speech_azimuths_reverb_mixed'], {}),
    }
    # side by side, each in a DDS domain of its own: the replays wait on recorded time more
    # than on the CPU (this module alone: 42 s of CPU in 69 s)
    with ExitStack() as domains, ThreadPoolExecutor(len(cases)) as pool:
        replays = {name: pool.submit(replay, bag, out / name, env=dict(
                       os.environ, **domains.enter_context(spare_domain())), **options)
                   for name, (bag, options) in cases.items()}
        return {name: future.result() for name, future in replays.items()}


def _ns(stamp):
    return stamp.sec * 10**9 + stamp.nanosec


def _seconds(stamp, truth):
    return (stamp.sec * 10**9 + stamp.nanosec - truth['start_ns']) / 1e9


def _estimates(messages, truth):
    """(time of the window centre in the bag, azimuth, confidence) of each estimate."""
    return [(_seconds(d.header.stamp, truth), a.data, c.data) for d, a, c in zip(
        messages.get(speech_topics.DIRECTION, []),
        messages.get(speech_topics.AZIMUTH, []),
        messages.get(speech_topics.CONFIDENCE, []))]


def _error(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _diagnostics(messages):
    return [{kv.key: kv.value for kv in array.status[0].values} | {'_level': array.status[0].level}
            for array in messages.get('/diagnostics', [])]


# The fan inside the head, seen from the array's centre (behind it): a talker on that
# bearing is whitened away with the fan (speech_event README, Limits).
FAN_BEARING_DEG = math.degrees(math.atan2(audio_scene.FAN_POSITION_M[1] - PEPPER.centre[1],
                                          audio_scene.FAN_POSITION_M[0] - PEPPER.centre[0]))


@needs_fan_recording
@pytest.mark.parametrize('room, tolerance_deg', [
    ('anechoic', 8.0), ('reverberant', 15.0), ('reverberant_in_head', 15.0),
    ('reverberant_mixed', 15.0)])
def test_speech_from_all_around_is_located(runs, room, tolerance_deg):
    messages, truth = runs[room]
    estimates = _estimates(messages, truth)
    tail_s = truth['audio']['room']['rt60_s'] or 0.0
    segments = truth['audio']['segments']
    if room == 'reverberant_in_head':
        on_fan_bearing = [s for s in segments if _error(s['azimuth_deg'], FAN_BEARING_DEG) < 30]
        assert len(on_fan_bearing) == 1       # 'what time is it', from 180 degrees
        segments = [s for s in segments if s not in on_fan_bearing]
    for segment in segments:
        heard = [(t, azimuth) for t, azimuth, _ in estimates
                 if segment['start_s'] - HALF_WINDOW_S <= t <= segment['end_s'] + tail_s
                 + HALF_WINDOW_S]
        assert heard, f'no estimate for {segment}'
        for t, azimuth in heard:
            assert _error(azimuth, segment['azimuth_deg']) <= tolerance_deg, (t, segment)
            # front and back: the estimate's x has the sign of the truth's (sides aside)
            truth_x = math.cos(math.radians(segment['azimuth_deg']))
            if abs(truth_x) > 0.5:
                assert math.cos(math.radians(azimuth)) * truth_x > 0, (t, azimuth, segment)
    silent = [t for t, _, _ in estimates if not any(
        s['start_s'] - HALF_WINDOW_S <= t <= s['end_s'] + tail_s + HALF_WINDOW_S
        for s in truth['audio']['segments'])]
    assert not silent, f'estimates published while nobody spoke, at {silent} s'


def test_outputs_agree_and_carry_the_audio_time_and_frame(runs):
    messages, truth = runs['anechoic']
    azimuths = [m.data for m in messages[speech_topics.AZIMUTH]]
    directions = messages[speech_topics.DIRECTION]
    poses = messages[speech_topics.SOURCE_POSE]
    markers = messages[speech_topics.VISUALIZATION]
    confidences = [m.data for m in messages[speech_topics.CONFIDENCE]]
    assert len(azimuths) == len(directions) == len(poses) == len(markers) == len(confidences)
    assert all(-180.0 < a <= 180.0 for a in azimuths) and min(confidences) >= 0.15
    centre = PEPPER.centre
    for azimuth, direction, pose, marker in zip(azimuths, directions, poses, markers):
        unit = np.array([math.cos(math.radians(azimuth)), math.sin(math.radians(azimuth)), 0])
        for message in (direction, pose, marker):
            assert message.header.frame_id == 'Head'
            assert message.header.stamp == direction.header.stamp
        vector = direction.vector
        assert np.allclose([vector.x, vector.y, vector.z], unit, atol=1e-6)
        position = pose.pose.position
        assert np.allclose([position.x, position.y, position.z], centre + 1.0 * unit, atol=1e-6)
        q = pose.pose.orientation
        assert _error(math.degrees(2 * math.atan2(q.z, q.w)), azimuth) < 1e-3
        assert marker.type == marker.ARROW and marker.scale.x == pytest.approx(1.0)
        assert marker.pose.orientation == q
    # stamps: centres of windows of 6 messages, i.e. 3 messages past a message boundary
    for direction in directions:
        t = _seconds(direction.header.stamp, truth) - HALF_WINDOW_S
        assert t / (CHUNK / FS) == pytest.approx(round(t / (CHUNK / FS)), abs=1e-4)
    diagnostics = _diagnostics(messages)
    assert diagnostics[-1]['estimates published'] == str(len(azimuths))
    assert max(float(d['audio messages per second']) for d in diagnostics) > 5.0
    compute_ms = [float(d['compute time per estimate max (ms)']) for d in diagnostics
                  if d['compute time per estimate max (ms)'] != 'none this period']
    assert compute_ms and 0.0 < max(compute_ms) < 1000.0


def test_smoothing_is_the_circular_mean_of_the_current_sound_event(runs):
    raw = _estimates(*runs['reverberant'])
    smoothed = _estimates(*runs['reverberant_smoothed'])
    assert [t for t, _, _ in smoothed] == [t for t, _, _ in raw]  # same windows accepted
    smoothed_something = False
    for k, (t, azimuth, _) in enumerate(smoothed):
        event = [raw[k][1]]
        j = k
        while j > 0 and raw[j][0] - raw[j - 1][0] < UPDATE_PERIOD_S + CHUNK / FS and \
                len(event) < 5:   # smoothing_window
            j -= 1
            event.append(raw[j][1])
        angles = np.radians(event)
        mean = math.degrees(math.atan2(np.sin(angles).sum(), np.cos(angles).sum()))
        assert _error(azimuth, mean) < 1e-3, (t, azimuth, event)
        smoothed_something |= len(event) > 1 and _error(azimuth, raw[k][1]) > 0.1
    assert smoothed_something


def test_driver_stamps_with_jitter_and_bursts_lose_no_estimate_and_keep_the_sound_time(runs):
    exact = _estimates(*runs['reverberant'])
    jittered = _estimates(*runs['reverberant_naoqi'])
    assert [a for _, a, _ in jittered] == [a for _, a, _ in exact]     # the same windows
    errors_ms = [abs(t - u) * 1e3 for (t, _, _), (u, _, _) in zip(jittered, exact)]
    assert max(errors_ms) < 10.0, errors_ms
    assert all(d['audio discontinuities'] == '0'
               for d in _diagnostics(runs['reverberant_naoqi'][0]))


@needs_fan_recording
@pytest.mark.parametrize('bag', ['noise_only', 'noise_only_in_head'])
def test_noise_alone_publishes_no_estimate_and_is_learned(bags, tmp_path, bag):
    """The fan alone (3 s): every window is one without speech, none published, and all
    but the last learned as the robot's noise."""
    messages, _ = replay(bags[bag], tmp_path / 'noise')
    assert not any(messages.get(topic) for topic in OUTPUTS)
    diagnostics = _diagnostics(messages)
    assert all(d['estimates published'] == '0' for d in diagnostics)
    assert max(int(d['windows without speech (speech gate)']) for d in diagnostics) >= 5
    assert max(float(d['robot noise learned (s)']) for d in diagnostics) >= 1.0


@needs_fan_recording
def test_without_the_speech_gate_and_whitening_the_fan_inside_the_head_is_what_is_heard(
        bags, tmp_path):
    """The spec's plain SRP-PHAT, ungated: estimates while only the fan is heard, and
    speech put at the fan's direction (behind the head) most of the time."""
    messages, truth = replay(bags['speech_azimuths_reverb_in_head'], tmp_path / 'plain',
                             speech_gate_threshold=0.0, noise_whitening=False)
    estimates = _estimates(messages, truth)
    segments = truth['audio']['segments']
    off = [_error(azimuth, s['azimuth_deg']) > 30.0 for t, azimuth, _ in estimates
           for s in segments if s['start_s'] <= t <= s['end_s']]
    assert off and sum(off) > len(off) / 2, off
    silent = [t for t, _, _ in estimates if not any(
        s['start_s'] - HALF_WINDOW_S <= t <= s['end_s'] + 0.4 + HALF_WINDOW_S
        for s in segments)]
    assert silent


@needs_fan_recording
def test_a_recording_of_the_robot_seeds_the_noise_and_a_wrong_one_stops_start_up(
        ros, process_runner, tmp_path):
    """The README's how-to: a 4-channel WAV of the robot alone, as audio_recorder writes it
    (3 s of the fan inside the head), seeds the noise at configure, before any audio; a
    stereo one stops start-up naming the parameter and what it needs."""
    from dataclasses import replace
    from diagnostic_msgs.msg import DiagnosticArray
    from speech_event.core.wav_recording import WavRecording
    fan, _ = audio_scene.synthesize(replace(audio_scene.noise_only(3.0), fan_model='in_head'))
    rows = [list(audio_scene.MICROPHONES).index(name) for name in PEPPER.names]
    pcm = np.clip(np.rint(fan[rows] * 32767.0), -32768, 32767).astype(np.int16)
    for name, channels in (('robot.wav', pcm), ('stereo.wav', pcm[:2])):
        recording = WavRecording([tmp_path / name], len(channels), max_duration_s=10)
        recording.write(channels, FS)
        recording.close()
    learned = []
    ros.node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda array: learned.extend(float(kv.value) for status in array.status
                                     if status.name.startswith('speech_localization')
                                     for kv in status.values
                                     if kv.key == 'robot noise learned (s)'), 10)

    def start(recording):
        return process_runner([executable_path(SPEC), '--ros-args', '--params-file',
                               default_params_file(SPEC), '-p',
                               f'array_noise_recording:={tmp_path / recording}'],
                              name=f'speech_localization_{recording}')
    process = start('robot.wav')
    wait_for(lambda: process.poll() is not None or learned, 30, what='diagnostics')
    assert process.poll() is None, log_text(process)
    assert learned[0] == pytest.approx(3.0, abs=0.1)
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=15) == 0, log_text(process)
    refused = start('stereo.wav')
    assert refused.wait(timeout=30) == 1, log_text(refused)
    assert "parameter 'array_noise_recording'" in log_text(refused)
    assert '2 channel(s) of 16-bit samples; it needs 4 channels' in log_text(refused)


# -- bad audio, sent straight to the node ------------------------------------------------

START_NS = 1_700_000_000 * 10**9


def _buffer(stamp_ns, data, channel_map=CHANNEL_MAP, frequency=FS):
    from naoqi_bridge_msgs.msg import AudioBuffer
    message = AudioBuffer(frequency=frequency, channel_map=list(channel_map), data=data.tolist())
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 10**9)
    message.header.frame_id = 'Head'
    return message


class _Stream:
    """Consecutive chunks of a plane wave from 60 degrees, stamped as naoqi_driver does: on
    arrival, just after their last sample."""

    LOOP_CHUNKS = 12

    def __init__(self):
        self.signals = plane_wave(60.0, self.LOOP_CHUNKS * CHUNK)
        self.index = 0
        self.labels = CHANNEL_MAP

    def next(self, skip=0):
        self.index += skip
        k = self.index
        self.index += 1
        stamp = START_NS + round((k + 1) * CHUNK * 1e9 / FS)
        start = k % self.LOOP_CHUNKS * CHUNK
        # interleaved as ALAudioDevice delivers it, labelled as naoqi_driver2 labels it
        return stamp, _buffer(stamp, interleave(self.signals[:, start:start + CHUNK]),
                              channel_map=self.labels)


def test_bad_audio_is_reported_and_survived(ros, process_runner):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from naoqi_bridge_msgs.msg import AudioBuffer
    # the stimulus is a plane wave of noise, not speech: the speech gate is off
    process = process_runner([executable_path(SPEC), '--ros-args', '--params-file',
                              default_params_file(SPEC), '-p', 'speech_gate_threshold:=0.0'],
                             name='speech_localization')
    directions, diagnostics = [], []
    ros.node.create_subscription(Vector3Stamped, speech_topics.DIRECTION,
                                 directions.append, 10)
    ros.node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    audio = ros.node.create_publisher(AudioBuffer, speech_topics.MICROPHONE, 50)
    wait_for(lambda: process.poll() is not None or audio.get_subscription_count() > 0
             and ros.node.count_publishers(speech_topics.DIRECTION) > 0, 30,
             what='the node to subscribe')
    assert process.poll() is None, log_text(process)
    stream = _Stream()

    def send_window(skip=0, n_messages=6):
        """Good messages (six: one estimate's worth); return the first one's first sample's
        time."""
        first, message = stream.next(skip)
        audio.publish(message)
        for _ in range(n_messages - 1):
            audio.publish(stream.next()[1])
        return first - round(CHUNK * 1e9 / FS)

    answered = send_until(send_window, lambda: directions)
    assert answered, f'no estimate from good audio:\n{log_text(process)}'
    first = directions[0].vector
    assert _error(math.degrees(math.atan2(first.y, first.x)), 60.0) < 3.0
    # the driver's other labelling of the same buffer (micro version 0): the same direction
    stream.labels, heard = [0, 2, 1, 4], len(directions)
    assert send_until(send_window, lambda: len(directions) > heard), log_text(process)
    relabelled = directions[-1].vector
    assert _error(math.degrees(math.atan2(relabelled.y, relabelled.x)), 60.0) < 3.0
    stream.labels = CHANNEL_MAP
    good = stream.signals[:, :CHUNK]
    bad = [_buffer(START_NS, interleave(good), frequency=16000),                 # wrong rate
           _buffer(START_NS, interleave(good)[:3 * CHUNK], channel_map=[3, 5, 0]),  # 3 mics
           _buffer(START_NS, interleave(good)[:-3]),                              # truncated
           _buffer(START_NS, np.zeros(0, np.int16))]                             # empty
    for message in bad:
        audio.publish(message)
    wait_for(lambda: 'audio at 16000 Hz, expected 48000 Hz' in log_text(process), 10,
             what='the wrong-rate warning')

    def bad_buffers_reported():
        for array in diagnostics:
            values = {kv.key: kv.value for kv in array.status[0].values}
            if values['bad buffers'] == '4':
                return array.status[0], values
    status, values = wait_for(bad_buffers_reported, 10, what='diagnostics of 4 bad buffers')
    assert status.level == status.WARN and 'empty audio buffer' in values['last bad buffer']
    # one warning per kind of problem (throttled per kind, not per call site)
    warnings = [line for line in log_text(process).splitlines()
                if '[WARN]' in line and 'skipped' in line]
    for problem in ('at 16000 Hz', 'lacks channel', 'not a whole number', 'empty audio buffer'):
        assert sum(problem in line for line in warnings) == 1, (problem, warnings)
    assert len(warnings) == 4, warnings

    # Ten lost messages: once the stamps show it (the stream stays late), the accumulation
    # restarts after the gap, and the estimates are of audio after it, timed as recorded.
    first_after_gap = send_window(skip=10, n_messages=7)     # 0.5 s of stamps after it
    wait_for(lambda: 'audio discontinuity of +853 ms' in log_text(process), 15,
             what='the gap warning')
    send_window()
    wait_for(lambda: any(_ns(d.header.stamp) > first_after_gap for d in directions), 15,
             what='an estimate after the gap')
    last_ns = _ns(directions[-1].header.stamp)
    window_start_ns = last_ns - 3 * CHUNK * 1e9 / FS
    assert window_start_ns >= first_after_gap - 1000
    assert (window_start_ns - first_after_gap) / (CHUNK * 1e9 / FS) == \
        pytest.approx(round((window_start_ns - first_after_gap) / (CHUNK * 1e9 / FS)), abs=1e-4)
    assert process.poll() is None
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=15) == 0, log_text(process)
