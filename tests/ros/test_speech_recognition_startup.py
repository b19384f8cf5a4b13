"""speech_recognition refuses to start, naming the parameter or file, when its configuration
or a model is unusable; it starts with the denoiser; it stops cleanly while serving a goal."""

import os

import numpy as np
import pytest

from conftest import log_text, wait_for
from dec_bags.processes import default_params_file, executable_path
from launch_all.core.nodes import NODES
from speech_event import topics as speech_topics

SPEC = NODES['speech_recognition']


def _start(process_runner, *parameters, env=None):
    command = [executable_path(SPEC), '--ros-args', '--params-file', default_params_file(SPEC)]
    for parameter in parameters:
        command += ['-p', parameter]
    return process_runner(command, name='speech_recognition', env=env)


def _failure(process_runner, *parameters, env=None):
    process = _start(process_runner, *parameters, env=env)
    assert process.wait(timeout=60) == 1, log_text(process)
    output = log_text(process)
    assert 'start-up failed' in output, output
    return output


@pytest.mark.parametrize('parameters, named', [
    (['neg_threshold:=0.8'], "'neg_threshold'"),                 # above speech_threshold
    (['min_speech_duration:=12.0'], "'min_speech_duration'"),    # above max_speech_duration_s
    (['language:=klingon'], "'language'"),
    (['language:=fr'], 'English-only'),                          # tiny.en cannot do French
    (['compute_type:=float16'], "'compute_type'"),               # not on this CPU
    (['channel:=12'], "'channel'"),
    (['channel:=7'], "not one of the array's microphones"),     # delay_and_sum's reference
    (['beamformer:=gsc'], "'beamformer'"),                      # not one of the choices
    (['array_noise_recording:=/nonexistent/robot.wav'], "'array_noise_recording'"),
    (['whisper_window_s:=5.0'], "'whisper_window_s'"),         # the decoder would repeat
], ids=['thresholds', 'durations', 'language', 'english_only', 'compute_type', 'channel',
        'channel_outside_the_array', 'beamformer', 'noise_recording', 'whisper_window'])
def test_bad_configuration_is_refused_by_name(process_runner, parameters, named):
    assert named in _failure(process_runner, *parameters)


def test_a_missing_whisper_model_names_where_it_looked_and_how_to_get_it(process_runner):
    output = _failure(process_runner, 'whisper_model_id:=faster-whisper-huge')
    assert 'share/speech_event/models/faster-whisper-huge' in output
    assert 'provision.py --only speech_event_whisper_tiny_en' in output


def test_a_hub_model_id_offline_fails_clearly(process_runner):
    output = _failure(process_runner, 'whisper_model_id:=deepdml/faster-whisper-large-v3-turbo-ct2',
                      env={'HF_HUB_OFFLINE': '1'})
    assert "'whisper_model_id'" in output and 'HF_HUB_OFFLINE' in output


def test_a_missing_vad_model_names_where_it_looked_and_how_to_get_it(process_runner, tmp_path):
    """An install of the package without its models: a prefix of its own, found first."""
    share = tmp_path / 'share'
    (share / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    (share / 'ament_index' / 'resource_index' / 'packages' / 'speech_event').touch()
    (share / 'speech_event' / 'models').mkdir(parents=True)
    env = {'AMENT_PREFIX_PATH': f"{tmp_path}{os.pathsep}{os.environ['AMENT_PREFIX_PATH']}"}
    output = _failure(process_runner, env=env)
    assert f'{share}/speech_event/models/silero_vad_v6.onnx' in output
    assert 'provision.py --only speech_event_silero_vad' in output


@pytest.mark.parametrize('table', [np.zeros((2, 3), np.float32),
                                   np.stack([np.linspace(0, 24000, 1025), np.ones(1025)])],
                         ids=['shape', 'rate'])
def test_a_bad_noise_profile_is_refused_by_name(process_runner, tmp_path, table):
    profile = tmp_path / 'profile.npy'
    np.save(profile, table.astype(np.float32))
    output = _failure(process_runner, 'noise_cleaning_enabled:=true',
                      f'noise_profile_path:={profile}')
    assert "'noise_profile_path'" in output and str(profile) in output


def test_the_denoiser_starts_with_the_packaged_profile(process_runner):
    process = _start(process_runner, 'noise_cleaning_enabled:=true')
    wait_for(lambda: process.poll() is not None or 'ready:' in log_text(process), 60,
             what='the node to be ready')
    assert process.poll() is None, log_text(process)
    # the packaged profile is Pepper's fan: its harmonics are notched
    assert 'denoiser on, notches at' in log_text(process) and ' 547' in log_text(process)


def test_a_stop_while_a_goal_waits_ends_the_goal_and_exits_cleanly(ros, process_runner):
    """The goal's execute callback blocks; the node must end it to stop (the executor waits
    for running callbacks) rather than hang until the goal's 600 s are up."""
    import signal
    import threading

    from rclpy.action import ActionClient

    from dec_interfaces.action import SpeechRecognition
    process = _start(process_runner)
    client = ActionClient(ros.node, SpeechRecognition, speech_topics.RECOGNITION_ACTION)
    assert client.wait_for_server(timeout_sec=60), log_text(process)
    accepted = threading.Event()
    sent = client.send_goal_async(SpeechRecognition.Goal(wait=600.0))
    sent.add_done_callback(lambda _f: accepted.set())
    assert accepted.wait(20) and sent.result().accepted
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=15) == 0, log_text(process)
    assert 'goal aborted (status was waiting): the node is shutting down' in log_text(process)
