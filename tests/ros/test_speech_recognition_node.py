"""speech_recognition as a process in continuous mode: generated speech in Pepper's fan noise
replayed through it (scripts/replay) and sent to it as naoqi AudioBuffers, judged by word
error rate; noise and silence, bad buffers, gaps, pausing, an utterance over the longest."""

import json
import signal
import threading
import time

import numpy as np
import pytest

from conftest import log_text, needs_fan_recording, wait_for
from cpu_kernels import kernel_env, transcript_kernels
from dec_bags import audio_scene
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.processes import default_params_file
from dec_bags.word_error_rate import word_error_rate
from launch_all.core.nodes import NODES
from speech_feed import (CLEAR_SNR_DB, AudioFeed, buffer, module_processes,  # noqa: F401
                         module_ros, scene, spoken_seconds, start_node)
from test_replay import read_bag, replay
from speech_event import topics as speech_topics

# Audio after each sentence: the node publishes an utterance only once it has heard
# utterance_pause_ms (800) of silence, and the VAD's hangover in fan noise is not constant
# (chunk boundaries shift with where processing resumed): 2 s after the speech leaves a margin
TAIL_S = 2.5

CONTINUOUS = 'action_server:=false'


class Listener:
    """What the node publishes, as it comes."""

    def __init__(self, ros):
        from diagnostic_msgs.msg import DiagnosticArray
        from std_msgs.msg import Float32, String
        self.texts, self.probabilities, self.diagnostics = [], [], []
        ros.node.create_subscription(String, speech_topics.TEXT,
                                     lambda m: self.texts.append(m.data), 10)
        ros.node.create_subscription(Float32, speech_topics.VAD_PROBABILITY,
                                     lambda m: self.probabilities.append(m.data), 1000)
        ros.node.create_subscription(DiagnosticArray, '/diagnostics',
                                     lambda m: self.diagnostics.append(m), 10)

    def latest_values(self):
        status = next(s for s in self.diagnostics[-1].status
                      if s.name.startswith('speech_recognition'))
        return {v.key: v.value for v in status.values}


@pytest.fixture(scope='module', params=transcript_kernels())
def node(module_ros, module_processes, request):  # noqa: F811 (fixtures)
    """The node in continuous mode, once under each of the CPU's Whisper kernels."""
    listener = Listener(module_ros)
    process = start_node(module_processes, module_ros, CONTINUOUS,
                         env=kernel_env(request.param))
    feed = AudioFeed(module_ros)
    feed.play(scene(None, 1.0), speed=4.0)       # lets discovery settle on the node's side
    yield process, feed, listener
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=20) == 0, log_text(process)


def _set_enabled(ros, enabled):
    from std_srvs.srv import SetBool
    client = ros.node.create_client(SetBool, speech_topics.SET_ENABLED)
    assert client.wait_for_service(timeout_sec=20)
    done = threading.Event()
    future = client.call_async(SetBool.Request(data=enabled))
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(10)
    ros.node.destroy_client(client)
    return future.result()


def _prob_count_after(listener, audio, before):
    """Wait until the node has scored all of `audio` (one probability per 32 ms chunk) and
    no more probabilities come: a busy machine may still be delivering earlier audio's
    when this test began, which would otherwise count as this audio's."""
    expected = before + audio.shape[1] // 3 // 512 - 1
    wait_for(lambda: len(listener.probabilities) >= expected, 30, what='the VAD to catch up')
    seen = {'count': -1, 'since': time.monotonic()}

    def quiet():
        if len(listener.probabilities) != seen['count']:
            seen.update(count=len(listener.probabilities), since=time.monotonic())
        return time.monotonic() - seen['since'] >= 0.5
    wait_for(quiet, 30, what='the VAD probabilities to stop coming')


@needs_fan_recording
def test_replayed_sentences_in_fan_noise_are_transcribed(tmp_path):
    # stamped as naoqi_driver does: on arrival, with jitter and late bursts
    bag = write_bag(SCENARIOS['asr_utterances_naoqi'](), tmp_path)
    params = tmp_path / 'continuous.yaml'
    params.write_text('speech_recognition:\n  ros__parameters:\n    action_server: false\n')
    result = replay('--bag', bag, '--out', tmp_path / 'out', '--nodes', 'speech_recognition',
                    '--params-file', default_params_file(NODES['speech_recognition']),
                    # recorded speed: faster, a busy 2-core machine loses best-effort audio
                    # messages, and a lost message rightly ends the utterance in progress
                    '--params-file', params, '--rate', '1', timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    truth = json.loads((tmp_path / 'asr_utterances_naoqi.truth.json').read_text())
    references = [segment['text'] for segment in truth['audio']['segments']]
    outputs = read_bag(tmp_path / 'out')
    texts = [m.data for m in outputs.get(speech_topics.TEXT, [])]
    # no utterance cut short by the driver's timing: its stamps never look like lost audio
    last = {v.key: v.value for s in outputs['/diagnostics'][-1].status for v in s.values}
    assert last['gaps'] == '0'
    # one transcript per sentence: none from the stretches of fan noise between them
    assert len(texts) == len(references), texts
    wer = word_error_rate(references, texts)
    assert wer <= 0.35, list(zip(references, texts))


def test_noise_and_silence_give_no_transcript(node):
    _process, feed, listener = node
    texts, before = len(listener.texts), len(listener.probabilities)
    noise_then_silence = np.concatenate([scene(None, 4.0, seed=11), scene(None, 2.0, snr_db=None)],
                                        axis=1)
    feed.play(noise_then_silence, speed=2.0)
    _prob_count_after(listener, noise_then_silence, before)
    assert len(listener.texts) == texts
    scored = np.array(listener.probabilities[before:])
    assert np.all(scored[-40:] == 0.0)         # digital silence: gated, the model not run
    assert np.median(scored[:100]) < 0.3       # fan noise: scored low


def test_bad_buffers_are_skipped_with_a_warning_each_and_audio_goes_on(node, module_ros):
    process, feed, listener = node
    payload = audio_scene.naoqi_chunks(scene(None, 0.1))[0]
    stamp = 1_800_000_000 * 10**9
    bad = {
        'audio at 44100 Hz, expected 48000 Hz': buffer(payload, stamp, frequency=44100),
        'is not a whole number of': buffer(payload[:-3], stamp),                     # truncated
        'lacks channel(s) [0]': buffer(payload[:3 * 4096], stamp, channel_map=(3, 5, 2)),
        'empty audio buffer': buffer(payload[:0], stamp),
        'empty channel_map': buffer(payload, stamp, channel_map=()),
    }
    for message in bad.values():
        feed.publish(message)
    wait_for(lambda: all(text in log_text(process) for text in bad), 10,
             what=f'a warning for each bad buffer in {process.log_path}')
    wait_for(lambda: listener.diagnostics and
             int(listener.latest_values()['bad buffers']) >= len(bad), 5,
             what='bad buffers counted in /diagnostics')
    # the node is still listening: a sentence after them is transcribed
    sentence = 'please follow me to the kitchen'
    texts = len(listener.texts)
    feed.play(scene(sentence, spoken_seconds(sentence) + TAIL_S, seed=1, snr_db=CLEAR_SNR_DB),
              speed=2.0)
    wait_for(lambda: len(listener.texts) > texts, 20, what='the sentence after bad buffers')
    assert word_error_rate([sentence], listener.texts[texts:]) <= 0.35


def test_a_stream_lacking_a_microphone_is_heard_on_the_channel_alone(node):
    """naoqi_driver configured for three microphones: the beamformer cannot run, the
    utterance is transcribed on `channel` (front-left), warned and counted."""
    process, feed, listener = node
    sentence = 'please follow me to the kitchen'
    texts = len(listener.texts)
    feed.play(scene(sentence, spoken_seconds(sentence) + TAIL_S, seed=1, snr_db=CLEAR_SNR_DB),
              speed=2.0, channel_map=(3, 0, 2))
    wait_for(lambda: len(listener.texts) > texts, 20, what='the sentence on three microphones')
    assert word_error_rate([sentence], listener.texts[texts:]) <= 0.35
    assert "lacks some of the array's channels" in log_text(process)
    wait_for(lambda: int(listener.latest_values()['one microphone']) >= 1, 5,
             what="'one microphone' counted in /diagnostics")


def test_a_gap_in_the_audio_is_noticed_and_ends_the_utterance(node):
    process, feed, listener = node
    sentence = 'could you tell me more about the exhibition in the main hall'
    audio = scene(sentence, spoken_seconds(sentence) + TAIL_S, seed=3, snr_db=CLEAR_SNR_DB)
    half = audio.shape[1] // 2 // 4096 * 4096
    texts = len(listener.texts)
    feed.play(audio[:, :half], speed=2.0)
    feed.skip(1.0)                                  # a second of messages lost
    feed.play(audio[:, half:], speed=2.0)
    wait_for(lambda: '+1000 ms of audio missing' in log_text(process), 10,
             what='the gap warning')
    # the first half was transcribed on its own, the rest as another segment
    wait_for(lambda: len(listener.texts) >= texts + 2, 20, what='both halves')
    # /diagnostics comes once a second: the report after the gap
    wait_for(lambda: int(listener.latest_values()['gaps']) >= 1, 5,
             what='the gap counted in /diagnostics')


def test_set_enabled_pauses_and_resumes_and_keeps_the_utterance_in_progress(node, module_ros):
    _process, feed, listener = node
    sentence = 'please bring me a glass of water from the table'
    audio = scene(sentence, spoken_seconds(sentence) + TAIL_S, seed=2, snr_db=CLEAR_SNR_DB)
    assert _set_enabled(module_ros, False).success
    texts = len(listener.texts)
    feed.play(audio, speed=2.0)                     # while paused: not heard at all
    wait_for(lambda: listener.diagnostics and listener.latest_values()['enabled'] == 'false',
             5, what='the pause in /diagnostics')
    assert len(listener.texts) == texts
    assert _set_enabled(module_ros, True).success
    # paused in the middle of the sentence: what was said so far is still transcribed
    cut = (int(0.5 * audio_scene.FS) + int(0.6 * spoken_seconds(sentence) * audio_scene.FS))
    cut = cut // 4096 * 4096
    feed.play(audio[:, :cut], speed=1.0)
    response = _set_enabled(module_ros, False)
    assert 'utterance in progress' in response.message
    wait_for(lambda: len(listener.texts) > texts, 20, what='the cut utterance')
    heard = listener.texts[-1].lower()
    assert 'please' in heard and 'table' not in heard, heard
    assert _set_enabled(module_ros, True).success
    texts = len(listener.texts)
    feed.play(audio, speed=2.0)
    wait_for(lambda: len(listener.texts) > texts, 20, what='the sentence after resuming')


def test_diagnostics_report_rates_and_costs(node):
    """Its own sentence, so the counts it checks do not depend on the tests before it."""
    _process, feed, listener = node
    wait_for(lambda: listener.diagnostics, 5, what='a /diagnostics report')
    transcribed = int(listener.latest_values()['segments transcribed'])
    sentence = 'where is the nearest lift please'
    texts = len(listener.texts)
    feed.play(scene(sentence, spoken_seconds(sentence) + TAIL_S, seed=4, snr_db=CLEAR_SNR_DB),
              speed=2.0)
    wait_for(lambda: len(listener.texts) > texts, 20, what='the sentence')
    wait_for(lambda: int(listener.latest_values()['segments transcribed']) > transcribed, 5,
             what='the segment counted in /diagnostics')
    values = listener.latest_values()
    assert values['mode'] == 'continuous'
    assert float(values['vad ms per chunk']) > 0
    assert float(values['transcription real-time factor']) > 0
    assert float(values['transcription s (mean)']) > 0


def test_an_utterance_longer_than_max_speech_duration_is_cut_and_goes_on(node):
    process, feed, listener = node
    long_scene = scene(audio_scene.LONG_SENTENCE, spoken_seconds(audio_scene.LONG_SENTENCE) + TAIL_S,
                       seed=5, snr_db=CLEAR_SNR_DB)
    texts = len(listener.texts)
    feed.play(long_scene, speed=3.0)
    wait_for(lambda: len(listener.texts) >= texts + 2, 30, what='the two pieces')
    first, rest = listener.texts[texts], ' '.join(listener.texts[texts + 1:])
    # the first piece is 10 s of speech: it ends before the last words, which come after
    assert first.lower().startswith('good afternoon') and 'cities' not in first.lower()
    assert 'cities' in rest.lower(), listener.texts[texts:]
