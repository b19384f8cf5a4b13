"""Cancelling a /speech_recognition_action goal while its utterance is being transcribed.

The node runs as a process with everything real but Whisper: a stand-in transcriber that
waits for a gate (tests/peers/gated_transcriber_node.py), so the goal stays in
'transcribing' until the test has cancelled it, however fast the machine transcribes.
"""

import signal
import sys
from pathlib import Path

import pytest
from action_msgs.msg import GoalStatus
from rclpy.action import ActionClient

from conftest import log_text, wait_for
from dec_interfaces.action import SpeechRecognition
from speech_feed import (CLEAR_SNR_DB, AudioFeed, Goal, LiveMicrophone,  # noqa: F401
                         module_processes, module_ros, scene, spoken_seconds, start_node)
from speech_event import topics as speech_topics

PEER = Path(__file__).parents[1] / 'peers' / 'gated_transcriber_node.py'
SENTENCE = 'when you are finished please come back and wait next to the door by the stairs'


@pytest.fixture(scope='module')
def gated(module_ros, module_processes, tmp_path_factory):  # noqa: F811 (fixtures)
    gate = tmp_path_factory.mktemp('gate') / 'open'
    # cut at 3 s: the segment ends (and is transcribed) while the sentence goes on
    process = start_node(module_processes, module_ros, 'max_speech_duration_s:=3.0',
                         executable=[sys.executable, PEER],
                         env={'DEC_TRANSCRIPTION_GATE': str(gate)})
    client = ActionClient(module_ros.node, SpeechRecognition, speech_topics.RECOGNITION_ACTION)
    assert client.wait_for_server(timeout_sec=30), log_text(process)
    microphone = LiveMicrophone(AudioFeed(module_ros))
    yield process, client, microphone, gate
    microphone.close()
    gate.touch()
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=20) == 0, log_text(process)


def test_cancel_while_transcribing_ends_the_goal_and_the_next_goal_is_served(gated):
    process, client, microphone, gate = gated
    goal = Goal(client, wait=10.0)
    microphone.say(scene(SENTENCE, spoken_seconds(SENTENCE) + 1.0, onset_s=0.3, seed=1,
                         snr_db=CLEAR_SNR_DB))
    wait_for(lambda: 'transcribing' in goal.feedback, 20, what='transcribing feedback')
    goal.cancel()
    response = goal.result(timeout=10)
    assert response.status == GoalStatus.STATUS_CANCELED, response
    assert response.result.transcription == ''
    assert goal.feedback == ['waiting', 'speech', 'transcribing']
    microphone.wait_until_said()

    # the cancelled transcription finishes once the gate opens, and is no one's result:
    # a new goal gets the next utterance's text, not the old one's
    gate.touch()
    goal = Goal(client, wait=10.0)
    microphone.say(scene('please wait here', 2.5, onset_s=0.3, seed=2, snr_db=CLEAR_SNR_DB))
    response = goal.result(timeout=30)
    assert response.status == GoalStatus.STATUS_SUCCEEDED, log_text(process)
    assert response.result.speech_detected
    assert response.result.transcription.startswith('gated transcription of ')
    samples = int(response.result.transcription.split()[-2])
    assert samples / 16000 == pytest.approx(response.result.audio_duration, abs=0.01)
    assert samples / 16000 < 2.5      # this utterance's audio, not the 3 s cut before it
    microphone.wait_until_said()
