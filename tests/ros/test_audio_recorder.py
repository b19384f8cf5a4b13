"""The audio recorder: WAV files (one multi-channel, or one per microphone) that read back
equal to the audio received, finalised on reaching max_duration_s and on SIGINT; an
unwritable path stops start-up naming it."""

import signal
import subprocess
import wave

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from scipy.io import wavfile

from audio_signals import CHANNEL_MAP, CHUNK, FS, PEPPER, interleave, plane_wave, send_until
from conftest import WORKSPACE, log_text, wait_for
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.processes import default_params_file, executable_path
from dec_bags.typestore import typestore
from launch_all.core.nodes import NODES
from speech_event import topics as speech_topics
from speech_event.core.audio_input import deinterleave
from speech_event.core.wav_recording import WavRecording, recording_paths

SPEC = NODES['audio_recorder']
MICROPHONE_FILES = ['front_left', 'front_right', 'rear_left', 'rear_right']


def _pcm(n, seed=0):
    return np.random.default_rng(seed).integers(-32768, 32768, (4, n), dtype=np.int16)


def _wav_frames(path):
    """Frames in a WAV file as its header says; 0 while it has no valid header."""
    try:
        with wave.open(str(path), 'rb') as wav:
            return wav.getnframes()
    except (OSError, EOFError, wave.Error):
        return 0


# -- the WAV writer ----------------------------------------------------------------------

def test_paths_follow_the_prefix():
    assert recording_paths('/data/run', PEPPER.names, False)[0].as_posix() == '/data/run.wav'
    assert [p.name for p in recording_paths('/data/run', PEPPER.names, True)] == \
        [f'run_{name}.wav' for name in MICROPHONE_FILES]


@pytest.mark.parametrize('split', [False, True], ids=['multichannel', 'split'])
def test_recording_reads_back_equal_and_is_valid_while_written(tmp_path, split):
    paths = recording_paths(str(tmp_path / 'rec'), PEPPER.names, split)
    recording = WavRecording(paths, 4, max_duration_s=60.0)
    pcm = _pcm(3 * CHUNK)
    for k in range(3):
        recording.write(pcm[:, k * CHUNK:(k + 1) * CHUNK], FS)
        # the header is rewritten after every write: valid WAV even before close()
        assert all(_wav_frames(path) == (k + 1) * CHUNK for path in paths)
    assert recording.close()
    if split:
        for row, path in enumerate(paths):
            rate, samples = wavfile.read(path)
            assert rate == FS and samples.dtype == np.int16 and np.array_equal(samples, pcm[row])
    else:
        rate, samples = wavfile.read(paths[0])
        assert rate == FS and samples.shape == (3 * CHUNK, 4) and np.array_equal(samples.T, pcm)


def test_recording_stops_exactly_at_the_limit(tmp_path):
    recording = WavRecording([tmp_path / 'rec.wav'], 4, max_duration_s=0.1)   # 4800 frames
    pcm = _pcm(2 * CHUNK)
    recording.write(pcm[:, :CHUNK], FS)
    assert not recording.closed
    recording.write(pcm[:, CHUNK:], FS)
    assert recording.closed and recording.frames_written == 4800
    recording.write(pcm, FS)                          # ignored once finished
    rate, samples = wavfile.read(tmp_path / 'rec.wav')
    assert np.array_equal(samples.T, pcm[:, :4800])


def test_a_recording_with_nothing_in_it_leaves_no_file(tmp_path):
    recording = WavRecording([tmp_path / 'rec.wav'], 4, max_duration_s=1.0)
    assert (tmp_path / 'rec.wav').exists()            # created at once: writability shows
    assert not recording.close()
    assert not (tmp_path / 'rec.wav').exists()


def test_a_change_of_rate_is_refused(tmp_path):
    recording = WavRecording([tmp_path / 'rec.wav'], 4, max_duration_s=1.0)
    recording.write(_pcm(100), FS)
    with pytest.raises(ValueError, match='audio at 16000 Hz, the recording is at 48000 Hz'):
        recording.write(_pcm(100), 16000)


def test_an_unwritable_path_is_named(tmp_path):
    with pytest.raises(OSError, match=f'cannot write {tmp_path}/missing/rec.wav'):
        WavRecording([tmp_path / 'missing' / 'rec.wav'], 4, max_duration_s=1.0)


# -- the node ----------------------------------------------------------------------------

def _params(tmp_path, **values):
    path = tmp_path / 'recorder.yaml'
    lines = ''.join(f'    {key}: {value}\n' for key, value in values.items())
    path.write_text(f'audio_recorder:\n  ros__parameters:\n{lines}')
    return path


@pytest.fixture(scope='module')
def noise_bag(tmp_path_factory):
    """3 s of fan noise, and the int16 samples of each microphone in it (geometry order)."""
    bag = write_bag(SCENARIOS['noise_only'](), tmp_path_factory.mktemp('bag'))
    chunks = []
    with AnyReader([bag], default_typestore=typestore()) as reader:
        for connection, _, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            chunks.append(deinterleave(message.data, message.channel_map, PEPPER.channels))
    return bag, np.concatenate(chunks, axis=1)


@pytest.mark.parametrize('split', [False, True], ids=['multichannel', 'split'])
def test_replayed_audio_is_recorded_sample_for_sample(noise_bag, tmp_path, split):
    bag, expected = noise_bag
    prefix = tmp_path / 'rec'
    params = _params(tmp_path, output_prefix=f'"{prefix}"', split_channels=str(split).lower())
    result = subprocess.run(
        [str(WORKSPACE / 'scripts' / 'replay'), '--bag', str(bag), '--out', str(tmp_path / 'out'),
         '--nodes', 'audio_recorder', '--params-file', str(default_params_file(SPEC)),
         '--params-file', str(params), '--rate', '2'],
        capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    log = (tmp_path / 'out.logs' / 'audio_recorder.log').read_text()
    assert 'recording finalised' in log          # on the SIGINT that replay ends with
    if split:
        for row, name in enumerate(MICROPHONE_FILES):
            rate, samples = wavfile.read(tmp_path / f'rec_{name}.wav')
            assert rate == FS and np.array_equal(samples, expected[row])
    else:
        rate, samples = wavfile.read(tmp_path / 'rec.wav')
        assert rate == FS and np.array_equal(samples.T, expected)


def test_the_files_are_finalised_at_max_duration_while_running(ros, process_runner, tmp_path):
    from naoqi_bridge_msgs.msg import AudioBuffer
    prefix = tmp_path / 'rec'
    params = _params(tmp_path, output_prefix=f'"{prefix}"', max_duration_s=0.2)   # 9600 frames
    process = process_runner([executable_path(SPEC), '--ros-args', '--params-file',
                              default_params_file(SPEC), '--params-file', params],
                             name='audio_recorder')
    audio = ros.node.create_publisher(AudioBuffer, speech_topics.MICROPHONE, 10)
    wait_for(lambda: process.poll() is not None or audio.get_subscription_count() > 0, 30,
             what='the recorder to subscribe')
    assert process.poll() is None, log_text(process)
    signals = plane_wave(30.0, 4 * CHUNK)
    sent = []
    for k in range(4):
        message = AudioBuffer(frequency=FS, channel_map=CHANNEL_MAP,
                              data=interleave(signals[:, k * CHUNK:(k + 1) * CHUNK]).tolist())
        message.header.stamp.sec, message.header.stamp.nanosec = divmod(
            1_700_000_000 * 10**9 + round(k * CHUNK * 1e9 / FS), 10**9)
        sent.append(deinterleave(message.data, CHANNEL_MAP, PEPPER.channels))
        # One message at a time, each once the previous is in the file. The recorder may
        # match this publisher a moment after this publisher matched it and miss the first
        # message: that one is sent again until it is in.
        in_file = min((k + 1) * CHUNK, 9600)
        written = send_until(lambda: audio.publish(message),
                             lambda: _wav_frames(f'{prefix}.wav') >= in_file,
                             tries=5 if k == 0 else 1)
        assert written, log_text(process)
        assert _wav_frames(f'{prefix}.wav') == in_file
    wait_for(lambda: 'recording finalised: 9600 frames' in log_text(process), 10,
             what='the recording to be finalised')
    assert process.poll() is None                  # still running, the files complete
    rate, samples = wavfile.read(f'{prefix}.wav')
    assert rate == FS and np.array_equal(samples.T, np.concatenate(sent, axis=1)[:, :9600])
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=15) == 0, log_text(process)


@pytest.mark.parametrize('split', [False, True], ids=['multichannel', 'split'])
def test_an_unwritable_path_stops_start_up_naming_it(process_runner, tmp_path, split):
    prefix = tmp_path / 'no_such_directory' / 'rec'
    params = _params(tmp_path, output_prefix=f'"{prefix}"', split_channels=str(split).lower())
    process = process_runner([executable_path(SPEC), '--ros-args', '--params-file',
                              default_params_file(SPEC), '--params-file', params],
                             name='audio_recorder')
    assert process.wait(timeout=30) == 1
    output = log_text(process)
    first_file = f'{prefix}_front_left.wav' if split else f'{prefix}.wav'
    assert 'start-up failed' in output and "'output_prefix'" in output
    assert f'cannot write {first_file}: No such file or directory' in output, output
