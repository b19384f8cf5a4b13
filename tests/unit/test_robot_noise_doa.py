"""robot_noise_doa: the localizer against Pepper's own fan. The speech gate keeps the fan
alone from giving estimates and gives its windows to learn; the whitened response finds a
talker that plain SRP-PHAT loses to the fan inside the head."""

import numpy as np
import pytest

from conftest import needs_fan_recording
from dec_bags import audio_scene
from speech_event.core import speech_recognition_setup as setup
from speech_event.core.noise_covariance import NoiseCovariance
from speech_event.core.robot_noise_doa import (MIN_NOISE_S, MIN_SPEECH_CHUNKS, SpeechGate,
                                               WhitenedSrp)
from speech_event.core.srp_phat import Localizer, SrpPhat, SrpPhatSettings, wrap_degrees

RATE = audio_scene.FS
MESSAGE = audio_scene.CHUNK_SAMPLES
WINDOW_MESSAGES = 6
POSITIONS = audio_scene.microphone_positions()
FRONT_LEFT = list(audio_scene.MICROPHONES).index('FRONT_LEFT')


def srp():
    return SrpPhat(POSITIONS, SrpPhatSettings(RATE, 1024, 36, 500, 2500))


def windows_of(audio, truth):
    """The node's windows (6 messages, one every 0.5 s of audio) with the gate's verdict at
    0.5, whether each lies at least half inside the request and whether wholly before it."""
    gate = SpeechGate(setup.load_vad(), RATE, 0.5)
    start_s, end_s = truth['segments'][0]['start_s'], truth['segments'][0]['end_s']
    scores = []
    for m in range(audio.shape[1] // MESSAGE):
        scores.append(gate.push(audio[FRONT_LEFT, m * MESSAGE:(m + 1) * MESSAGE]))
        first = m + 1 - WINDOW_MESSAGES
        if first >= 0 and first % 6 == 0:
            a, b = first * MESSAGE / RATE, (m + 1) * MESSAGE / RATE
            yield (audio[:, first * MESSAGE:(m + 1) * MESSAGE],
                   sum(scores[-WINDOW_MESSAGES:]) >= MIN_SPEECH_CHUNKS,
                   min(b, end_s) - max(a, start_s) >= (b - a) / 2,
                   b <= start_s)


@needs_fan_recording
@pytest.mark.parametrize('fan_model', ['in_head', 'mixed'])
def test_the_talker_is_found_past_the_fan_and_the_fan_alone_gives_nothing(fan_model):
    """4 s of the fan alone, then a request from 60 degrees at 10 dB: every fan-only window
    is 'no_speech' and learned; the request is located within 5 degrees against the noise,
    where plain SRP-PHAT points more than 30 degrees off, at the fan, most of the time."""
    utterances = [audio_scene.Utterance('please follow me to the kitchen', 4.0, 60.0)]
    audio, truth = audio_scene.synthesize(
        audio_scene.AudioScenario(7.0, utterances, fan_model=fan_model), seed=6)
    whitened = WhitenedSrp(srp(), POSITIONS, NoiseCovariance(4, 1024, RATE, 30.0))
    localizer = Localizer(srp(), 0.001, 0.15, None, whitened)
    plain = Localizer(srp(), 0.001, 0.15, None)
    located, plain_located = [], []
    for window, speech, inside, before in windows_of(audio, truth):
        result = localizer.process(window, True, speech)
        if before:
            assert result.verdict == 'no_speech'
        if inside:
            assert speech
            assert result.verdict == 'accepted'
            located.append(result.azimuth_deg)
            plain_located.append(plain.process(window, True).azimuth_deg)
    assert whitened.noise.noise_s >= 3.0       # the fan-only windows but the last, learned
    assert located and max(abs(wrap_degrees(np.array(located) - 60.0))) <= 5.0, located
    assert np.median(abs(wrap_degrees(np.array(plain_located) - 60.0))) > 30.0, plain_located


def test_noise_is_learned_one_window_late_and_only_between_speech():
    """A window without speech is learned once the next one is without speech too; one with
    speech drops the one before it (a soft onset sounds like noise to the VAD)."""
    rng = np.random.default_rng(7)
    whitened = WhitenedSrp(srp(), POSITIONS, NoiseCovariance(4, 1024, RATE, 30.0))
    localizer = Localizer(srp(), 0.001, 0.15, None, whitened)
    window = 0.01 * rng.standard_normal((4, WINDOW_MESSAGES * MESSAGE)).astype(np.float32)
    one_window_s = whitened.noise.noise_s
    for speech, learned_windows in ((False, 0), (False, 1), (True, 1), (False, 1),
                                    (False, 2), (False, 3)):
        result = localizer.process(window, True, speech)
        assert result.verdict == ('no_speech' if not speech else result.verdict)
        if learned_windows == 1 and one_window_s == 0.0:
            one_window_s = whitened.noise.noise_s
        assert whitened.noise.noise_s == pytest.approx(learned_windows * one_window_s)
    assert one_window_s >= MIN_NOISE_S        # one window is enough to start whitening
    assert whitened.ready
    # a break in the audio: the window before it is not learned after it
    localizer.process(window, True, False)
    before = whitened.noise.noise_s
    localizer.process(window, False, False)
    assert whitened.noise.noise_s == before


def test_the_gate_scores_speech_high_and_the_fan_low():
    utterances = [audio_scene.Utterance('please follow me to the kitchen', 1.0, 0.0)]
    audio, truth = audio_scene.synthesize(audio_scene.AudioScenario(4.0, utterances), seed=8)
    verdicts = [(speech, inside, before) for _, speech, inside, before in
                windows_of(audio, truth)]
    assert all(speech for speech, inside, _ in verdicts if inside)
    assert not any(speech for speech, _, before in verdicts if before)


def test_the_noise_must_match_the_localizer():
    with pytest.raises(ValueError, match='nfft and rate'):
        WhitenedSrp(srp(), POSITIONS, NoiseCovariance(4, 512, 16000, 30.0))
