"""speech_recognition as a process in action mode: /speech_recognition_action goals against a
live stream of Pepper's fan noise into which sentences are spoken, as a behaviour
controller would use it: timeouts, results, cancelling while waiting and during speech, a
second goal, speech begun before the goal, pausing (cancelling while transcribing:
test_speech_recognition_cancel.py)."""

import signal

import pytest
from action_msgs.msg import GoalStatus
from rclpy.action import ActionClient
from std_msgs.msg import Float32
from std_srvs.srv import SetBool

from conftest import log_text, wait_for
from cpu_kernels import kernel_env, transcript_kernels
from dec_bags.word_error_rate import word_error_rate, words
from dec_common.core.stamps import stamp_ns
from dec_interfaces.action import SpeechRecognition
from dec_interfaces.msg import Utterance
from speech_feed import (CLEAR_SNR_DB, AudioFeed, Goal, LiveMicrophone,  # noqa: F401
                         module_processes, module_ros, scene, spoken_seconds, start_node,
                         wait_future)
from speech_event import topics as speech_topics
from speech_event.speech_event_parameters import SPEECH_RECOGNITION_PARAMETERS

MAX_SPEECH_S = 3.0       # short, so that a cut (and its slow transcription) comes soon
SENTENCE = 'please follow me to the kitchen'
LONG_SENTENCE = 'when you are finished please come back and wait next to the door by the stairs'
PRE_SPEECH_S = next(spec.default for spec in SPEECH_RECOGNITION_PARAMETERS
                    if spec.name == 'pre_speech_buffer_ms') / 1000


@pytest.fixture(scope='module', params=transcript_kernels())
def server(module_ros, module_processes, request):  # noqa: F811 (fixtures)
    """The action server, once under each of the CPU's Whisper kernels."""
    process = start_node(module_processes, module_ros, f'max_speech_duration_s:={MAX_SPEECH_S}',
                         env=kernel_env(request.param))
    client = ActionClient(module_ros.node, SpeechRecognition, speech_topics.RECOGNITION_ACTION)
    assert client.wait_for_server(timeout_sec=30), log_text(process)
    probabilities = []
    module_ros.node.create_subscription(Float32, speech_topics.VAD_PROBABILITY,
                                        lambda m: probabilities.append(m.data), 100)
    microphone = LiveMicrophone(AudioFeed(module_ros))
    yield process, client, microphone, probabilities
    microphone.close()
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=20) == 0, log_text(process)


@pytest.fixture(scope='module')
def utterances(module_ros):  # noqa: F811 (fixture)
    """What the node publishes on /speech_event/utterance."""
    received = []
    module_ros.node.create_subscription(Utterance, speech_topics.UTTERANCE, received.append, 10)
    return received


@pytest.fixture(autouse=True)
def silence_between_tests(server):
    """Each test starts on silence: nothing left queued (a failed test may leave speech
    behind) and the node's segmenter idle, so no utterance carries over into the next goal."""
    yield
    _process, _client, microphone, probabilities = server
    microphone.clear()
    heard = len(probabilities)
    quiet_chunks = 20     # 640 ms below neg_threshold: longer than min_silence_duration_ms
    wait_for(lambda: len(probabilities) - heard >= quiet_chunks and
             max(probabilities[-quiet_chunks:]) < 0.35, 15, what='the node to hear silence')


def _speech(text, seed=1):
    return scene(text, spoken_seconds(text) + 1.0, onset_s=0.3, seed=seed, snr_db=CLEAR_SNR_DB)


def test_no_speech_within_wait_gives_an_empty_result(server):
    _process, client, _microphone, _probabilities = server
    goal = Goal(client, wait=1.5)
    assert goal.handle.accepted
    response = goal.result()
    assert response.status == GoalStatus.STATUS_SUCCEEDED
    result = response.result
    assert (result.transcription, result.speech_detected, result.audio_duration,
            result.transcription_time) == ('', False, 0.0, 0.0)
    assert goal.feedback == ['waiting']


def test_a_sentence_said_within_wait_is_the_result(server, utterances):
    _process, client, microphone, _probabilities = server
    before = len(utterances)
    goal = Goal(client, wait=5.0)
    microphone.say(_speech(SENTENCE))
    response = goal.result()
    assert response.status == GoalStatus.STATUS_SUCCEEDED
    result = response.result
    assert result.speech_detected
    assert word_error_rate([SENTENCE], [result.transcription]) <= 0.35, result.transcription
    # the segment: the sentence plus the pre-speech buffer and a little of the silence after
    assert (spoken_seconds(SENTENCE) < result.audio_duration
            < spoken_seconds(SENTENCE) + PRE_SPEECH_S + 0.6)
    assert 0.0 < result.transcription_time < 10.0
    wait_for(lambda: goal.feedback == ['waiting', 'speech', 'transcribing'], 5,
             what=f'the feedback sequence (got {goal.feedback})')
    # in action mode too, the goal's transcript goes out with its time span: the audio
    # transcribed, from its first sample to the silence (the audio ends 32 ms into it)
    wait_for(lambda: len(utterances) > before, 5, what='the utterance')
    [utterance] = utterances[before:]
    assert utterance.text == result.transcription
    span_s = (stamp_ns(utterance.end) - stamp_ns(utterance.start)) / 1e9
    assert span_s == pytest.approx(result.audio_duration - 0.032, abs=0.05)
    microphone.wait_until_said()


def test_cancel_while_waiting(server):
    _process, client, _microphone, _probabilities = server
    goal = Goal(client, wait=60.0)
    wait_for(lambda: goal.feedback == ['waiting'], 10, what='waiting feedback')
    goal.cancel()
    response = goal.result(timeout=5)
    assert response.status == GoalStatus.STATUS_CANCELED
    assert response.result.transcription == ''


def test_cancel_during_speech(server):
    _process, client, microphone, _probabilities = server
    goal = Goal(client, wait=10.0)
    microphone.say(_speech(LONG_SENTENCE))
    wait_for(lambda: 'speech' in goal.feedback, 10, what='speech feedback')
    goal.cancel()
    response = goal.result(timeout=5)
    assert response.status == GoalStatus.STATUS_CANCELED
    assert 'transcribing' not in goal.feedback
    microphone.wait_until_said()


def test_a_second_goal_is_rejected_while_one_is_served(server):
    process, client, _microphone, _probabilities = server
    first = Goal(client, wait=30.0)
    second = Goal(client, wait=1.0)
    assert first.handle.accepted and not second.handle.accepted
    wait_for(lambda: 'another goal is being served' in log_text(process), 5,
             what='the rejection in the log')
    first.cancel()
    assert first.result(timeout=5).status == GoalStatus.STATUS_CANCELED
    third = Goal(client, wait=0.5)                 # once it is over, goals are welcome again
    assert third.handle.accepted and third.result().status == GoalStatus.STATUS_SUCCEEDED


def test_a_goal_with_a_negative_wait_is_rejected(server):
    _process, client, _microphone, _probabilities = server
    assert not Goal(client, wait=-1.0).handle.accepted


# tiny.en reads this sentence at its margin: "Please follow my kitchen." in about one loaded
# clean-clone run in six (CI 2026-12-24, clean-clone run 2026-12-25, the node's log showing one
# 2.4 s utterance, no gap), depending on the fan noise the node learned during the module's
# earlier tests, whose length varies with the machine's load. Every run checks the property
# and the transcript; a second run with other noise history tells the margin from a fault.
@pytest.mark.flaky(reruns=1)
def test_speech_begun_before_the_goal_is_not_missed(server):
    """vad_always_active (the default): the utterance under way when the goal arrives is the
    goal's, from its onset on."""
    process, client, microphone, probabilities = server
    heard = len(probabilities)
    microphone.say(_speech(SENTENCE, seed=2))
    wait_for(lambda: any(p >= 0.7 for p in probabilities[heard:]), 10,
             what='the onset to be detected')
    response = Goal(client, wait=1.0).result()
    assert response.result.speech_detected
    assert word_error_rate([SENTENCE], [response.result.transcription]) <= 0.35, (
        response.result.transcription, log_text(process)[-3000:])
    # its first word was heard (Whisper sometimes puts a filler such as "so" before it)
    assert 'please' in words(response.result.transcription)[:2], response.result.transcription
    microphone.wait_until_said()


def test_while_paused_a_goal_hears_nothing_and_after_resuming_it_does(server, module_ros):
    _process, client, microphone, _probabilities = server
    switch = module_ros.node.create_client(SetBool, speech_topics.SET_ENABLED)
    assert switch.wait_for_service(timeout_sec=10)
    assert wait_future(switch.call_async(SetBool.Request(data=False))).success
    goal = Goal(client, wait=2.0)
    microphone.say(_speech(SENTENCE, seed=3))
    assert not goal.result().result.speech_detected
    microphone.wait_until_said()
    assert wait_future(switch.call_async(SetBool.Request(data=True))).success
    goal = Goal(client, wait=5.0)
    microphone.say(_speech(SENTENCE, seed=3))
    assert goal.result().result.speech_detected
    microphone.wait_until_said()
