"""speech_recognition's plain modules without ROS: streaming resampling, early transcription,
the goal's state, the word error rate, and faster-whisper on generated speech."""

import threading

import numpy as np
import pytest
from scipy.signal import resample_poly

from conftest import WORKSPACE, wait_for
from dec_bags import audio_scene
from dec_bags.word_error_rate import word_error_rate, word_errors, words
from speech_event.core.listen_goal import SPEECH, TRANSCRIBING, WAITING, ListenGoal
from speech_event.core.segment_transcriber import (Context, SegmentTranscriber, WhisperTranscriber,
                                                   _after_prefix)
from speech_event.core.speech_segmenter import (Segment, SegmentEnded, SpeechPaused,
                                           SpeechResumed)
from speech_event.core.streaming_resampler import StreamingResampler

WHISPER_TINY = WORKSPACE / 'speech_event' / 'models' / 'faster-whisper-tiny.en'


@pytest.mark.parametrize('input_rate', [48000, 44100, 16000, 8000])
def test_streamed_resampling_equals_resampling_the_whole_signal(input_rate):
    signal = np.random.default_rng(0).standard_normal(input_rate).astype(np.float32)
    resampler = StreamingResampler(input_rate, 16000)
    blocks, start, sizes = [], 0, [4096, 1, 7, 300, 4096, 13]
    for k in range(10**6):
        if start >= len(signal):
            break
        blocks.append(resampler.process(signal[start:start + sizes[k % len(sizes)]]))
        start += sizes[k % len(sizes)]
    streamed = np.concatenate(blocks)
    whole = resample_poly(signal, 16000, input_rate)
    assert len(whole) - 40 <= len(streamed) <= len(whole)    # only the look-ahead is pending
    np.testing.assert_allclose(streamed, whole[:len(streamed)], atol=2e-6)


def test_resampling_each_message_alone_leaves_edge_artefacts_that_streaming_avoids():
    # blocks of 4095 = 3 x 1365 samples, so resampling them alone cannot drift in time and
    # every difference is at the block edges
    block = 4095
    t = np.arange(block * 24) / 48000
    tone = (0.5 * np.sin(2 * np.pi * 440 * t)).astype(np.float32)
    whole = resample_poly(tone, 1, 3)
    per_message = np.concatenate([resample_poly(tone[k:k + block], 1, 3)
                                  for k in range(0, len(tone), block)])
    resampler = StreamingResampler(48000, 16000)
    streamed = np.concatenate([resampler.process(tone[k:k + block])
                               for k in range(0, len(tone), block)])
    error = np.abs(per_message - whole)
    assert np.max(error) > 0.05
    assert np.median(error) < 1e-4                 # ... the error is at the edges only
    assert np.max(np.abs(streamed - whole[:len(streamed)])) < 1e-5


def test_reset_starts_a_new_stream():
    resampler = StreamingResampler(48000, 16000)
    signal = np.random.default_rng(1).standard_normal(9000).astype(np.float32)
    first = resampler.process(signal)
    resampler.process(signal[::-1])
    resampler.reset()
    np.testing.assert_array_equal(resampler.process(signal), first)


def _segment(number, end_sample, seconds=1.0):
    return Segment(number, np.zeros(int(seconds * 16000), np.float32), seconds, end_sample,
                   end_sample - 512)


class _RecordingWhisper:
    """Stands in for Whisper: remembers what it was given, can be held at a gate."""

    def __init__(self):
        self.calls = []
        self.gate = threading.Event()
        self.gate.set()

    def __call__(self, audio):
        self.gate.wait(10)
        self.calls.append(len(audio))
        return f'text {len(self.calls)}'


def test_an_early_transcription_is_used_when_the_segment_ends_as_announced():
    whisper = _RecordingWhisper()
    transcriber = SegmentTranscriber(whisper)
    segment = _segment(1, 16000)
    early = transcriber.handle(SpeechPaused(segment))
    future = transcriber.handle(SegmentEnded(segment, 'silence'))
    assert future is early
    assert future.result(10).text == 'text 1' and len(whisper.calls) == 1
    assert transcriber.early_results_used == 1
    transcriber.shutdown()


def test_an_early_transcription_is_dropped_when_speech_resumes():
    whisper = _RecordingWhisper()
    whisper.gate.clear()                      # the first job blocks until released
    transcriber = SegmentTranscriber(whisper)
    transcriber.handle(SpeechPaused(_segment(1, 16000)))
    transcriber.handle(SpeechResumed(1))
    longer = _segment(1, 32000, seconds=2.0)
    transcriber.handle(SpeechPaused(longer))
    transcriber.handle(SpeechResumed(1))
    final = _segment(1, 48000, seconds=3.0)
    whisper.gate.set()
    result = transcriber.handle(SegmentEnded(final, 'silence')).result(10)
    assert result.audio_s == 3.0 and transcriber.early_results_used == 0
    transcriber.shutdown()
    # the withdrawn job that had not started never ran
    assert 2 * 16000 not in whisper.calls


def test_the_denoiser_runs_before_whisper():
    whisper = _RecordingWhisper()
    transcriber = SegmentTranscriber(whisper,
                                     prepare=lambda segment: (segment.audio[:100], None))
    transcriber.handle(SegmentEnded(_segment(1, 16000), 'silence')).result(10)
    assert whisper.calls == [100]
    transcriber.shutdown()


class _ContextWhisper:
    """Stands in for Whisper: records the context it was given with each utterance; can be
    held at a gate."""

    def __init__(self):
        self.contexts = []
        self.gate = None

    def __call__(self, audio, context=None):
        if self.gate is not None:
            self.gate.wait(10)
        self.contexts.append(None if context is None else (context.text, len(context.audio)))
        return f'utterance {len(self.contexts)}'


def _after(segment, gap_s, seconds=1.0, number=None):
    """A segment beginning `gap_s` after `segment` ended."""
    return _segment(number or segment.number + 1,
                    segment.end_sample + int((gap_s + seconds) * 16000), seconds)


def test_an_utterance_soon_after_another_is_transcribed_with_it_as_context():
    whisper = _ContextWhisper()
    transcriber = SegmentTranscriber(whisper, context_window_s=5.0)
    first = _segment(1, 16000)
    transcriber.handle(SegmentEnded(first, 'silence')).result(10)
    second = _after(first, gap_s=2.0, seconds=2.0)
    transcriber.handle(SpeechPaused(second))            # the early job gets the context too
    assert transcriber.handle(SegmentEnded(second, 'silence')).result(10).text == 'utterance 2'
    late = _after(second, gap_s=6.0)                     # beyond the window: alone
    transcriber.handle(SegmentEnded(late, 'silence')).result(10)
    transcriber.shutdown()
    assert whisper.contexts == [None, ('utterance 1', 16000), None]


def test_context_only_from_a_talker_where_this_one_stands():
    """The beamformer's directions: the previous utterance from 50 degrees away is context,
    from 90 degrees away (another talker) it is not; from one microphone (no direction) it
    is. Angles wrap: 170 and -170 are 20 apart."""
    whisper = _ContextWhisper()
    directions = iter([0.0, 50.0, 140.0, None, 170.0, -170.0])
    transcriber = SegmentTranscriber(
        whisper, prepare=lambda segment: (segment.audio, next(directions)),
        context_window_s=5.0, context_max_turn_deg=60.0)
    segment = _segment(1, 16000)
    transcriber.handle(SegmentEnded(segment, 'silence')).result(10)
    for _ in range(5):
        segment = _after(segment, gap_s=1.0)
        transcriber.handle(SegmentEnded(segment, 'silence')).result(10)
    transcriber.shutdown()
    assert [c and c[0] for c in whisper.contexts] == [
        None, 'utterance 1', None, 'utterance 3', 'utterance 4', 'utterance 5']


def test_no_context_after_a_stream_restart_or_when_disabled():
    whisper = _ContextWhisper()
    transcriber = SegmentTranscriber(whisper, context_window_s=5.0)
    transcriber.handle(SegmentEnded(_segment(1, 5 * 16000), 'silence')).result(10)
    # a reset (gap in the audio) starts stream positions again from 0
    transcriber.handle(SegmentEnded(_segment(2, 16000), 'silence')).result(10)
    transcriber.shutdown()
    restarted = SegmentTranscriber(whisper, context_window_s=5.0)
    first = _segment(1, 16000)
    restarted.handle(SegmentEnded(first, 'silence')).result(10)
    restarted.forget_context()                 # positions after a restart can look recent
    second = _after(first, gap_s=0.5)
    restarted.handle(SegmentEnded(second, 'silence')).result(10)
    restarted.shutdown()
    # a result that comes after a restart is not kept as context either
    held = _ContextWhisper()
    held.gate = threading.Event()
    late = SegmentTranscriber(held, context_window_s=5.0)
    pending = late.handle(SegmentEnded(first, 'silence'))
    late.forget_context()
    held.gate.set()
    pending.result(10)
    late.handle(SegmentEnded(second, 'silence')).result(10)
    late.shutdown()
    assert held.contexts == [None, None]
    disabled = SegmentTranscriber(whisper)
    first = _segment(1, 16000)
    disabled.handle(SegmentEnded(first, 'silence')).result(10)
    soon = _after(first, gap_s=0.5)
    disabled.handle(SegmentEnded(soon, 'silence')).result(10)
    # the speech after a max_speech_duration_s cut follows with no gap at all
    disabled.handle(SegmentEnded(_after(soon, gap_s=0.0), 'max_duration')).result(10)
    disabled.shutdown()
    assert whisper.contexts == [None] * 7


def test_a_withdrawn_early_transcription_is_never_context():
    whisper = _ContextWhisper()
    transcriber = SegmentTranscriber(whisper, context_window_s=5.0)
    first = _segment(1, 16000)
    transcriber.handle(SpeechPaused(first))      # announced ...
    wait_for(lambda: whisper.contexts, 10, what='the early transcription')
    transcriber.handle(SpeechResumed(1))         # ... done, then the speaker goes on
    later = _after(first, gap_s=1.0)
    assert transcriber.handle(SegmentEnded(later, 'silence')).result(10).text
    transcriber.shutdown()
    # the early job ran to the end, and still its text is not the later one's context
    assert whisper.contexts == [None, None]


def test_whisper_keeps_only_the_words_after_the_context():
    whisper = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True)
    first, second = 'please follow me', 'thank you very much'
    speech = [resample_poly(audio_scene.speak(text), 1, 3).astype(np.float32) * 0.3
              for text in (first, second)]
    pause = np.zeros(8000, np.float32)
    context = Context(np.concatenate([speech[0], pause]), whisper(speech[0]), 16000)
    assert word_error_rate([first], [context.text]) == 0
    assert word_error_rate([second], [whisper(speech[1], context)]) <= 0.25


def test_the_vocabulary_is_in_the_prompt_with_context_and_without():
    """faster-whisper's own hotwords are dropped where a prefix is forced (the context), so
    the node gives the vocabulary as the prompt's previous text: the same prompt without a
    prefix as faster-whisper's with those hotwords, and the text kept with one."""
    hotwords = 'Pepper. Amina. Kigali.'
    whisper = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True,
                                 prompt_text=hotwords)
    tokenizer, model = whisper._tokenizer, whisper._model
    hotword_tokens = tokenizer.encode(' ' + hotwords)
    assert whisper.prompt() == model.get_prompt(tokenizer, [], without_timestamps=True,
                                                hotwords=hotwords)
    with_context = whisper.prompt(prefix='Where is the library?')
    assert with_context[:len(hotword_tokens) + 1] == [tokenizer.sot_prev, *hotword_tokens]
    assert with_context[-len(tokenizer.encode(' Where is the library?')):] == \
        tokenizer.encode(' Where is the library?')
    plain = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True)
    assert tokenizer.sot_prev not in plain.prompt(prefix='Where is the library?')
    assert whisper.prompt(prefix='Where is the library?', with_text=False) == \
        plain.prompt(prefix='Where is the library?')


def test_the_text_after_the_context_starts_at_its_first_word():
    assert _after_prefix('Take me to the Kigali room. Ask Amara to come.',
                         'Take me to the Kigali room') == 'Ask Amara to come.'
    assert _after_prefix('Hello there. How are you?', 'Hello there.') == 'How are you?'
    assert _after_prefix('Something else entirely', 'Hello there.') == 'Something else entirely'


def test_a_goal_follows_its_own_segment_only():
    goal = ListenGoal()
    assert goal.status == WAITING and goal.wants(7)
    goal.speech_started(3)
    goal.speech_started(4)                    # a second onset while in speech: not ours
    assert goal.status == SPEECH and goal.segment_number == 3
    assert goal.wants(3) and not goal.wants(4)
    goal.speech_discarded(3)                  # too short: wait for the next one
    assert goal.status == WAITING
    goal.speech_started(5)
    future = SegmentTranscriber(_RecordingWhisper()).handle(
        SegmentEnded(_segment(5, 16000), 'silence'))
    goal.segment_ended(_segment(4, 16000), future)
    assert goal.status == SPEECH
    goal.segment_ended(_segment(5, 16000), future)
    assert goal.status == TRANSCRIBING and goal.transcription is future
    # every status passed through is kept for the feedback, in order
    assert goal.statuses == [WAITING, SPEECH, WAITING, SPEECH, TRANSCRIBING]
    assert goal.statuses_after(3) == [SPEECH, TRANSCRIBING]


def test_word_error_rate_counts_edits_after_normalising():
    assert words('Hello, Robot! Turn-around.') == ['hello', 'robot', 'turn', 'around']
    assert word_errors(['a', 'b', 'c'], ['a', 'x', 'c', 'd']) == 2   # a substitution, an insertion
    assert word_errors(['a', 'b', 'c'], []) == 3
    assert word_error_rate(['hello robot', 'please follow me'],
                           ['Hello robot.', 'please follow']) == pytest.approx(1 / 5)
    with pytest.raises(ValueError):
        word_error_rate(['a'], ['a', 'b'])


def test_whisper_tiny_transcribes_a_generated_sentence():
    whisper = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True)
    sentence = 'please bring me a glass of water'
    speech = resample_poly(audio_scene.speak(sentence), 1, 3).astype(np.float32) * 0.3
    assert word_error_rate([sentence], [whisper(speech)]) <= 0.15


def test_an_english_only_model_refuses_another_language():
    with pytest.raises(ValueError, match='English-only'):
        WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'fr', local_files_only=True)
