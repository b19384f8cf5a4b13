"""end_turn_on_sentence through the node: a request that Whisper hears as a finished
sentence is answered once its segment has ended, not after utterance_pause_ms; with the
parameter off the node waits the pause out. The pause is made 4 s long so that the two
cannot be confused whatever the machine's speed (the request's transcript comes about 1 s
after its end here)."""

import signal
import time

import pytest
from std_msgs.msg import String

from conftest import log_text, needs_fan_recording, wait_for
from speech_feed import (CLEAR_SNR_DB, AudioFeed, module_processes,  # noqa: F401
                         module_ros, scene, spoken_seconds, start_node)
from speech_event import topics as speech_topics

PAUSE_S = 4.0
ONSET_S = 0.5          # speech_feed.scene's
SENTENCE = 'please follow me to the kitchen'


@needs_fan_recording
@pytest.mark.parametrize('end_turn_on_sentence', [True, False])
def test_a_finished_sentence_is_answered_without_waiting_out_the_pause(
        module_ros, module_processes, end_turn_on_sentence):  # noqa: F811 (fixtures)
    arrivals = []
    subscription = module_ros.node.create_subscription(
        String, speech_topics.TEXT, lambda m: arrivals.append((time.monotonic(), m.data)), 10)
    process = start_node(module_processes, module_ros, 'action_server:=false',
                         f'utterance_pause_ms:={round(PAUSE_S * 1000)}',
                         f'end_turn_on_sentence:={str(end_turn_on_sentence).lower()}')
    try:
        speech_s = spoken_seconds(SENTENCE)
        audio = scene(SENTENCE, ONSET_S + speech_s + PAUSE_S + 2.0, seed=1,
                      snr_db=CLEAR_SNR_DB)
        started = time.monotonic()
        AudioFeed(module_ros).play(audio, speed=1.0)
        wait_for(lambda: arrivals, 10, what=f'the transcript ({process.log_path})')
        arrived, text = arrivals[0]
        after_speech_s = arrived - (started + ONSET_S + speech_s)
        assert 'kitchen' in text.lower(), text
        if end_turn_on_sentence:
            assert text.rstrip().endswith('.') and after_speech_s < PAUSE_S - 1.5, \
                (text, after_speech_s)
        else:
            assert after_speech_s > PAUSE_S - 0.5, (text, after_speech_s)
    finally:
        module_ros.node.destroy_subscription(subscription)
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=20) == 0, log_text(process)
