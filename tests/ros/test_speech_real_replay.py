"""Real speech, stamped as naoqi_driver stamps it, replayed through speech_recognition
(continuous mode) and speech_localization together, twice under the CPU's first Whisper
kernel and once under each other (cpu_kernels): each turn is one transcript, the sentence
said with a pause included, under every kernel; the same transcripts in the two replays
under one kernel; the speaker's direction for each clip, with no estimate lost to the
driver's timing."""

import json

import pytest

from conftest import needs_fan_recording
from cpu_kernels import kernel_env, transcript_kernels
from dec_bags import audio_scene
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.processes import default_params_file
from dec_bags.word_error_rate import word_error_rate
from launch_all.core.nodes import NODES
from test_replay import read_bag, replay
from speech_event import topics as speech_topics
from speech_event.core.segment_transcriber import ends_sentence

pytestmark = [needs_fan_recording, pytest.mark.skipif(
    not (audio_scene.SPEECH_DEV / 'transcripts.tsv').is_file(),
    reason=f'the real speech clips are not at {audio_scene.SPEECH_DEV}')]

# one seed's noise draw: its node WER measured 0.19-0.25 (scripts/bench asr averages three)
WER_BOUND = 0.4
AZIMUTH_TOLERANCE_DEG = 15.0
HALF_WINDOW_S = 3 * audio_scene.CHUNK_SAMPLES / audio_scene.FS


KERNELS = transcript_kernels()


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """{kernel: [the replays' outputs]}: two under the first kernel, one under the others."""
    out = tmp_path_factory.mktemp('real_speech')
    bag = write_bag(SCENARIOS['real_speech'](), out)
    params = out / 'continuous.yaml'
    params.write_text('speech_recognition:\n  ros__parameters:\n    action_server: false\n')
    outputs = {}
    for k, kernel in enumerate([KERNELS[0]] + KERNELS):
        result = replay('--bag', bag, '--out', out / f'run{k}',
                        '--nodes', 'speech_recognition,speech_localization', '--lockstep',
                        '--params-file', default_params_file(NODES['speech_recognition']),
                        '--params-file', params, '--rate', '1',
                        # the last transcript may come seconds after the audio on a loaded
                        # machine: replay's default 1 s of quiet output could end it first
                        '--settle', '6', timeout=240, env=kernel_env(kernel))
        assert result.returncode == 0, result.stdout + result.stderr
        outputs.setdefault(kernel, []).append(read_bag(out / f'run{k}'))
    return outputs, json.loads((out / 'real_speech.truth.json').read_text())


def _texts(messages):
    return [m.data for m in messages.get(speech_topics.TEXT, [])]


def _last_diagnostics(messages, prefix):
    arrays = [s for array in messages['/diagnostics'] for s in array.status
              if s.name.startswith(prefix)]
    return {v.key: v.value for v in arrays[-1].values}


@pytest.mark.parametrize('kernel', KERNELS)
def test_each_turn_is_one_transcript_and_the_words_are_heard(runs, kernel):
    replays, truth = runs
    first = replays[kernel][0]
    segments = truth['audio']['segments']
    texts = _texts(first)
    # seven clips in six turns: the sentence said with a pause comes out whole, or, where
    # Whisper heard its first clip as a finished sentence (end_turn_on_sentence), in two
    # transcripts, the first ending the sentence; never in more
    split = len(texts) == len(audio_scene.REAL_SPEECH_TURNS) + 1
    assert split or len(texts) == len(audio_scene.REAL_SPEECH_TURNS), texts
    assert not split or (ends_sentence(texts[0]) and 'selfish' not in texts[0].lower()), texts
    first_turn = ' '.join(texts[:1 + split]).lower()
    assert 'young man' in first_turn and 'selfish' in first_turn, texts
    wer = word_error_rate([' '.join(s['text'] for s in segments)], [' '.join(texts)])
    assert wer <= WER_BOUND, list(zip([s['text'] for s in segments], texts))
    assert _last_diagnostics(first, 'speech_recognition')['gaps'] == '0'


def test_two_lockstep_replays_give_the_same_transcripts(runs):
    replays, _ = runs
    first, second = replays[KERNELS[0]]
    assert _texts(first) and _texts(first) == _texts(second)


def test_each_clip_is_located_with_no_estimate_lost(runs):
    replays, truth = runs
    first = replays[KERNELS[0]][0]
    start_ns = truth['start_ns']
    estimates = [((d.header.stamp.sec * 10**9 + d.header.stamp.nanosec - start_ns) / 1e9, a.data)
                 for d, a in zip(first[speech_topics.DIRECTION],
                                 first[speech_topics.AZIMUTH])]
    tail_s = truth['audio']['room']['rt60_s']
    for segment in truth['audio']['segments']:
        heard = [azimuth for t, azimuth in estimates
                 if segment['start_s'] + HALF_WINDOW_S <= t <= segment['end_s'] - HALF_WINDOW_S]
        assert heard, segment
        errors = [abs((a - segment['azimuth_deg'] + 180.0) % 360.0 - 180.0) for a in heard]
        assert max(errors) <= AZIMUTH_TOLERANCE_DEG, (segment, heard)
    nobody = [t for t, _ in estimates if not any(
        s['start_s'] - HALF_WINDOW_S <= t <= s['end_s'] + tail_s + HALF_WINDOW_S
        for s in truth['audio']['segments'])]
    assert not nobody, nobody
    assert _last_diagnostics(first, 'speech_localization')['audio discontinuities'] == '0'
