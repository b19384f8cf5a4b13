"""utterance_joiner: segments separated by short pauses become one utterance with the pause's
audio between them, announced early at each pause; long pauses, blips, the longest
utterance and a forced end; and the real-speech turn the joiner is for, through Silero VAD."""

import numpy as np
import pytest

from conftest import needs_fan_recording
from dec_bags import audio_scene
from speech_event.core.silero_vad import CHUNK_SAMPLES
from speech_event.core.speech_segmenter import (SegmentDiscarded, SegmentEnded, SpeechPaused,
                                           SpeechResumed, SpeechSegmenter, SpeechStarted)
from speech_event.core.utterance_joiner import UtteranceJoiner
from test_vad_segmenter import RATE, _segments, chunks, config, of_type, vad  # noqa: F401

needs_speech_dev = pytest.mark.skipif(
    not (audio_scene.SPEECH_DEV / 'transcripts.tsv').is_file(),
    reason=f'the real speech clips are not at {audio_scene.SPEECH_DEV}')


def run(probabilities, pause_ms=700, finish=False, is_complete=None, completed_after=None,
        **overrides):
    """Segmenter and joiner on chunks whose samples are their own index; all events.
    `completed_after` (chunks): each announced utterance is said to read complete that many
    chunks after its announcement, as the node does when its early transcript ends a
    sentence."""
    segmenter = SpeechSegmenter(config(**overrides))
    joiner = UtteranceJoiner(RATE, pause_ms, segmenter.config.max_speech_s, is_complete)
    events, verdicts = [], {}
    for index, probability in enumerate(probabilities):
        chunk = np.full(CHUNK_SAMPLES, index, np.float32)
        if index in verdicts:
            events += joiner.completed(verdicts.pop(index))
        new = joiner.push(chunk, segmenter.push(chunk, probability))
        if completed_after is not None:
            verdicts.update({index + completed_after: e.segment.key
                             for e in of_type(new, SpeechPaused)})
        events += new
    if finish:
        events += joiner.finish(segmenter.finish())
    return events, joiner


def speech(seconds):
    return [0.9] * chunks(seconds)


def quiet(seconds):
    return [0.1] * chunks(seconds)


def test_segments_with_a_short_pause_are_one_utterance_with_the_pause_audio():
    probabilities = quiet(0.5) + speech(1.0) + quiet(0.5) + speech(0.8) + quiet(1.0)
    events, joiner = run(probabilities)
    assert [type(e) for e in events] == [SpeechStarted, SpeechPaused, SpeechResumed,
                                         SpeechPaused, SegmentEnded]
    utterance = of_type(events, SegmentEnded)[0].segment
    assert utterance.number == 1 and utterance.speech_s == pytest.approx(1.8, abs=0.07)
    # the audio runs unbroken from the first lead-in to the last pad: the pause as heard
    traced = utterance.audio[::CHUNK_SAMPLES]
    assert np.all(np.diff(utterance.audio) >= 0) and np.all(np.diff(traced) <= 1)
    assert utterance.end_sample - len(utterance.audio) == chunks(0.5) * CHUNK_SAMPLES - 3200
    # the last announcement is the utterance that ends: its early transcription is used
    assert of_type(events, SpeechPaused)[-1].segment.key == utterance.key
    assert joiner.open_utterance is None


def test_the_utterance_ends_once_the_pause_reaches_pause_ms():
    events, _ = run(quiet(0.5) + speech(1.0) + quiet(0.68))
    assert not of_type(events, SegmentEnded)       # a segment ended, the utterance waits
    events, _ = run(quiet(0.5) + speech(1.0) + quiet(0.72))
    assert len(of_type(events, SegmentEnded)) == 1


def test_a_pause_of_pause_ms_or_more_separates_utterances():
    events, _ = run(quiet(0.5) + speech(1.0) + quiet(0.8) + speech(0.8) + quiet(1.0))
    ended = of_type(events, SegmentEnded)
    assert [e.segment.number for e in ended] == [1, 2]
    assert [e.number for e in of_type(events, SpeechStarted)] == [1, 2]


def test_pause_ms_at_most_min_silence_leaves_every_segment_an_utterance():
    probabilities = quiet(0.5) + speech(1.0) + quiet(0.5) + speech(0.8) + quiet(1.0)
    segmenter_only = SpeechSegmenter(config())
    expected = []
    for index, probability in enumerate(probabilities):
        expected += segmenter_only.push(np.full(CHUNK_SAMPLES, index, np.float32), probability)
    events, _ = run(probabilities, pause_ms=400)
    assert [type(e) for e in events] == [type(e) for e in expected]
    assert [e.segment.key for e in of_type(events, SegmentEnded)] == \
        [e.segment.key for e in of_type(expected, SegmentEnded)]


def test_a_blip_in_the_pause_is_ignored_and_the_early_result_stays_valid():
    probabilities = quiet(0.5) + speech(1.0) + quiet(0.45) + speech(0.1) + quiet(1.0)
    events, _ = run(probabilities)
    assert not of_type(events, SegmentDiscarded)
    ended = of_type(events, SegmentEnded)
    assert len(ended) == 1 and ended[0].segment.speech_s == pytest.approx(1.0, abs=0.04)
    assert of_type(events, SpeechPaused)[-1].segment.key == ended[0].segment.key


def test_a_lone_blip_is_discarded_under_its_utterance_number():
    events, _ = run(quiet(0.5) + speech(0.1) + quiet(1.0))
    assert [type(e) for e in events] == [SpeechStarted, SegmentDiscarded]
    assert events[1].number == 1


def test_a_blip_is_discarded_only_once_the_pause_is_over():
    # the segmenter drops it after 400 ms of silence; the joiner waits out its 700 ms
    events, joiner = run(quiet(0.5) + speech(0.1) + quiet(0.6))
    assert not of_type(events, SegmentDiscarded) and joiner.open_utterance == 1
    events, _ = run(quiet(0.5) + speech(0.1) + quiet(0.75))
    assert len(of_type(events, SegmentDiscarded)) == 1


def test_a_blip_followed_by_speech_within_the_pause_begins_the_utterance():
    """A turn's first words scored as a blip (after digital silence Silero fires late and
    briefly), the rest of the turn within the pause: one utterance, from the blip's lead-in."""
    probabilities = quiet(0.5) + speech(0.15) + quiet(0.5) + speech(1.0) + quiet(1.0)
    events, _ = run(probabilities)
    assert [type(e) for e in events] == [SpeechStarted, SpeechResumed, SpeechPaused,
                                         SegmentEnded]
    utterance = of_type(events, SegmentEnded)[0].segment
    assert utterance.number == 1 and utterance.speech_s == pytest.approx(1.15, abs=0.07)
    assert utterance.end_sample - len(utterance.audio) == chunks(0.5) * CHUNK_SAMPLES - 3200
    traced = utterance.audio[::CHUNK_SAMPLES]
    assert np.all(np.diff(utterance.audio) >= 0) and np.all(np.diff(traced) <= 1)


def test_an_utterance_of_max_speech_takes_no_more_segments():
    # the first utterance's audio (lead-in, speech, pad) is over 2 s when the next begins
    probabilities = quiet(0.5) + speech(1.9) + quiet(0.5) + speech(1.0) + quiet(1.0)
    events, _ = run(probabilities, max_speech_s=2.0)
    assert [e.segment.number for e in of_type(events, SegmentEnded)] == [1, 2]
    assert [e.number for e in of_type(events, SpeechStarted)] == [1, 2]


def test_finish_ends_the_utterance_held_in_its_pause():
    events, joiner = run(quiet(0.5) + speech(1.0) + quiet(0.5), finish=True)
    ended = of_type(events, SegmentEnded)
    assert len(ended) == 1 and joiner.open_utterance is None


def test_an_utterance_that_reads_complete_ends_with_its_segment_not_its_pause():
    # verdict before the segment ends (400 ms of silence): it ends there, 700 ms not waited
    events, joiner = run(quiet(0.5) + speech(1.0) + quiet(0.45), is_complete=lambda _: False,
                         completed_after=3)
    assert len(of_type(events, SegmentEnded)) == 1 and joiner.open_utterance is None
    # verdict after the segment ended, in the pause: it ends at the verdict
    events, _ = run(quiet(0.5) + speech(1.0) + quiet(0.6), is_complete=lambda _: False,
                    completed_after=16)
    ended = of_type(events, SegmentEnded)
    assert len(ended) == 1 and ended[0].segment.speech_s == pytest.approx(1.0, abs=0.04)
    assert of_type(events, SpeechPaused)[-1].segment.key == ended[0].segment.key
    # no verdict: the pause is waited out, as without the judge
    events, _ = run(quiet(0.5) + speech(1.0) + quiet(0.6), is_complete=lambda _: False)
    assert not of_type(events, SegmentEnded)


def test_speech_resuming_in_the_pause_asks_the_judge_and_follows_its_answer():
    probabilities = quiet(0.5) + speech(1.0) + quiet(0.5) + speech(0.8) + quiet(1.0)
    asked = []

    def judge(answer):
        return lambda utterance: asked.append(utterance.key) or answer

    split, _ = run(probabilities, is_complete=judge(True))
    assert [e.segment.number for e in of_type(split, SegmentEnded)] == [1, 2]
    assert [e.number for e in of_type(split, SpeechStarted)] == [1, 2]
    first, second = (e.segment for e in of_type(split, SegmentEnded))
    assert asked == [first.key] and first.speech_s == pytest.approx(1.0, abs=0.04)
    assert second.speech_s == pytest.approx(0.8, abs=0.07)
    joined, _ = run(probabilities, is_complete=judge(False))
    assert [e.segment.number for e in of_type(joined, SegmentEnded)] == [1]
    assert of_type(joined, SegmentEnded)[0].segment.speech_s == pytest.approx(1.8, abs=0.07)
    # an utterance already known to read complete is not asked about again
    asked.clear()
    known, _ = run(probabilities, is_complete=judge(False), completed_after=14)
    assert [e.segment.number for e in of_type(known, SegmentEnded)] == [1, 2] and not asked


def test_reset_drops_the_held_utterance():
    _, joiner = run(quiet(0.5) + speech(1.0) + quiet(0.5))
    assert joiner.open_utterance == 1
    joiner.reset()
    assert joiner.open_utterance is None


@needs_speech_dev
@needs_fan_recording
def test_a_real_sentence_said_with_a_pause_stays_one_utterance(vad):
    """The first turn of the real-speech scenario: one sentence in two clips, 0.3 s apart,
    in fan noise. The segmenter alone cuts it at the pause; the joiner keeps it whole."""
    audio, truth = audio_scene.synthesize(audio_scene.real_speech(), seed=0)
    front_left = list(audio_scene.MICROPHONES).index('FRONT_LEFT')
    first_turn_end = truth['segments'][1]['end_s'] + 1.5
    signal = audio[front_left, :round(first_turn_end * audio_scene.FS)]
    pieces, _ = _segments(vad, signal, utterance_pause_ms=400)
    whole, _ = _segments(vad, signal)
    assert len(pieces) == 2 and len(whole) == 1
    # from the first clip's onset to the second clip's end (their faint edges aside)
    start_s = (whole[0].end_sample - len(whole[0].audio)) / RATE
    assert start_s < truth['segments'][0]['start_s'] + 0.2
    assert whole[0].end_sample / RATE > truth['segments'][1]['end_s'] - 0.2
