"""The VAD side of speech_recognition without ROS: the two-threshold segmenter on chosen
probabilities, Silero VAD on a stream, and the front end on generated speech in fan noise."""

import numpy as np
import pytest

from conftest import WORKSPACE, needs_fan_recording
from dec_bags import audio_scene
from speech_event.core.silero_vad import CHUNK_SAMPLES, SileroVad
from speech_event.core.speech_front_end import SpeechFrontEnd
from speech_event.core.speech_segmenter import (TRAILING_PAD_MS, VAD_ONSET_LAG_MS,
                                                SegmentDiscarded, SegmentEnded,
                                                SegmenterConfig, SpeechPaused, SpeechResumed,
                                                SpeechSegmenter, SpeechStarted)
from speech_event.speech_event_parameters import SPEECH_RECOGNITION_PARAMETERS

VAD_MODEL = WORKSPACE / 'speech_event' / 'models' / 'silero_vad_v6.onnx'
PACKAGED_UTTERANCE_PAUSE_MS = next(spec.default for spec in SPEECH_RECOGNITION_PARAMETERS
                                   if spec.name == 'utterance_pause_ms')
RATE = 16000
CHUNK_S = CHUNK_SAMPLES / RATE


def config(**overrides):
    values = dict(sample_rate=RATE, speech_threshold=0.7, neg_threshold=0.35,
                  min_silence_ms=400, min_speech_s=0.3, max_speech_s=10.0, pre_speech_ms=200)
    values.update(overrides)
    return SegmenterConfig(**values)


def run(segmenter, probabilities):
    """Feed chunks whose samples are their own index (to trace the audio); all events."""
    events = []
    for probability in probabilities:
        index = segmenter._position // CHUNK_SAMPLES
        events += segmenter.push(np.full(CHUNK_SAMPLES, index, np.float32), probability)
    return events


def chunks(seconds):
    return round(seconds / CHUNK_S)


def of_type(events, kind):
    return [e for e in events if isinstance(e, kind)]


def test_a_segment_spans_the_pre_speech_buffer_to_the_trailing_pad():
    segmenter = SpeechSegmenter(config())
    probabilities = [0.1] * 20 + [0.9] * chunks(1.0) + [0.1] * chunks(1.0)
    events = run(segmenter, probabilities)
    assert [type(e) for e in events] == [SpeechStarted, SpeechPaused, SegmentEnded]
    segment = of_type(events, SegmentEnded)[0].segment
    first_chunk, last_chunk = segment.audio[0], segment.audio[-1]
    # 200 ms before the onset (chunk 20), i.e. from inside chunk 13
    pad = round(TRAILING_PAD_MS * RATE / 1000)
    assert segment.audio.size == round(0.2 * RATE) + chunks(1.0) * CHUNK_SAMPLES + pad
    silence_start = (20 + chunks(1.0)) * CHUNK_SAMPLES
    assert first_chunk == 13 and last_chunk == (silence_start + pad - 1) // CHUNK_SAMPLES
    assert segment.speech_s == pytest.approx(chunks(1.0) * CHUNK_S)
    # the announced segment is the final one, so its early transcription can be used
    assert of_type(events, SpeechPaused)[0].segment.key == segment.key


def test_the_lead_in_reaches_back_to_likely_speech_within_the_lookback():
    # first words between the thresholds (0.5), a dip, the onset 0.48 s later
    probabilities = [0.1] * 20 + [0.5] * 5 + [0.1] * 10 + [0.9] * chunks(1.0) + [0.1] * 20
    for lookback_ms, first_chunk in ((0, 35 - 7), (1000, 20 - 7), (300, 35 - 7)):
        segmenter = SpeechSegmenter(config(onset_lookback_ms=lookback_ms))
        noise_config = SpeechSegmenter(config(onset_lookback_ms=lookback_ms, pre_speech_ms=600))
        (noisy,) = [e.segment for e in run(noise_config, [0.1] * 20 + probabilities)
                    if isinstance(e, SegmentEnded)]
        (segment,) = [e.segment for e in run(segmenter, probabilities)
                      if isinstance(e, SegmentEnded)]
        # 200 ms before the earliest likely chunk (or the onset): from inside chunk 13 or 28
        assert segment.audio[0] == first_chunk, lookback_ms
        assert segment.audio[round(0.2 * RATE)] == first_chunk + 7
        assert segment.speech_s == pytest.approx(chunks(1.0) * CHUNK_S)   # from the onset
        # the noise-only part, the beamformer's sample of the noise: the 600 ms buffer
        # less the VAD's onset lag before the first likely chunk
        assert noisy.noise_samples == round((0.6 - VAD_ONSET_LAG_MS / 1000) * RATE), \
            lookback_ms


def test_a_stream_begun_just_before_speech_has_only_its_audio_before_as_noise():
    segmenter = SpeechSegmenter(config(pre_speech_ms=600))
    (segment,) = [e.segment for e in run(segmenter, [0.1] * 10 + [0.9] * chunks(1.0)
                                         + [0.1] * 20) if isinstance(e, SegmentEnded)]
    assert segment.noise_samples == 10 * CHUNK_SAMPLES - round(VAD_ONSET_LAG_MS * RATE / 1000)
    (segment,) = [e.segment for e in run(SpeechSegmenter(config()), [0.1] * 3 + [0.9] * chunks(
        1.0) + [0.1] * 20) if isinstance(e, SegmentEnded)]
    assert segment.noise_samples == 0          # less than the lag: no noise sample


def test_probabilities_between_the_thresholds_neither_start_nor_end_silence():
    segmenter = SpeechSegmenter(config())
    assert run(segmenter, [0.5] * 50) == []                   # no onset below 0.7
    events = run(segmenter, [0.9] * 10 + [0.5] * 50)         # 1.6 s at 0.5: still speech
    assert [type(e) for e in events] == [SpeechStarted]
    events = run(segmenter, [0.2] + [0.5] * chunks(0.4))     # silence began at 0.2 ...
    assert of_type(events, SegmentEnded)                      # ... and 0.5 did not stop it


def test_speech_resuming_within_min_silence_continues_the_segment():
    segmenter = SpeechSegmenter(config())
    events = run(segmenter, [0.9] * 20 + [0.1] * chunks(0.3) + [0.9] * 20 + [0.1] * 20)
    assert [type(e) for e in events] == [SpeechStarted, SpeechPaused, SpeechResumed,
                                         SpeechPaused, SegmentEnded]
    assert len(of_type(events, SegmentEnded)) == 1
    paused = of_type(events, SpeechPaused)
    assert paused[0].segment.key != of_type(events, SegmentEnded)[0].segment.key
    assert paused[1].segment.key == of_type(events, SegmentEnded)[0].segment.key


def test_short_segments_are_discarded_and_never_announced():
    segmenter = SpeechSegmenter(config(min_speech_s=0.3))
    events = run(segmenter, [0.9] * chunks(0.2) + [0.1] * 20)
    assert [type(e) for e in events] == [SpeechStarted, SegmentDiscarded]
    assert of_type(events, SegmentDiscarded)[0].speech_s == pytest.approx(0.192)


def test_long_speech_is_cut_at_max_duration_and_goes_on_in_a_new_segment():
    segmenter = SpeechSegmenter(config(max_speech_s=2.0, pre_speech_ms=0))
    events = run(segmenter, [0.9] * chunks(3.0) + [0.1] * 20)
    ended = of_type(events, SegmentEnded)
    assert [e.cause for e in ended] == ['max_duration', 'silence']
    assert ended[0].segment.speech_s == pytest.approx(2.0, abs=CHUNK_S)
    # no sample lost or repeated between the two pieces
    assert ended[0].segment.audio[-1] + 1 == ended[1].segment.audio[0]


def test_finish_cuts_the_open_segment_and_reset_forgets_it():
    segmenter = SpeechSegmenter(config())
    run(segmenter, [0.9] * 20)
    assert segmenter.open_segment == 1
    (ended,) = segmenter.finish()
    assert isinstance(ended, SegmentEnded) and ended.cause == 'forced'
    assert segmenter.open_segment is None and segmenter.finish() == []
    run(segmenter, [0.9] * 5)
    segmenter.reset()
    assert segmenter.open_segment is None
    assert of_type(run(segmenter, [0.9]), SpeechStarted)[0].number == 3   # numbers go on


@pytest.fixture(scope='module')
def vad():
    return SileroVad(VAD_MODEL)


def _speech(text, rate=RATE):
    return (0.1 * audio_scene.speak(text)[::audio_scene.FS // rate]).astype(np.float32)


def _chunked_probabilities(vad, signal):
    vad.reset()
    n = len(signal) // CHUNK_SAMPLES
    return np.array([vad.probability(signal[k * CHUNK_SAMPLES:(k + 1) * CHUNK_SAMPLES])
                     for k in range(n)])


@needs_fan_recording
def test_silero_scores_speech_high_and_fan_noise_low(vad):
    fan = np.load(audio_scene.FAN_NOISE_PATH)[::3].astype(np.float32)
    noise = 0.01 * fan / fan.std()
    speech = _speech('please follow me to the kitchen')
    assert np.median(_chunked_probabilities(vad, noise)) < 0.2
    assert np.median(_chunked_probabilities(vad, speech)) > 0.8


def test_silero_state_carries_across_chunks(vad):
    speech = _speech('hello robot')
    streamed = _chunked_probabilities(vad, speech)
    vad.reset()
    fresh = []
    for k in range(len(streamed)):
        vad.reset()            # every chunk as if it were a new stream
        fresh.append(vad.probability(speech[k * CHUNK_SAMPLES:(k + 1) * CHUNK_SAMPLES]))
    assert np.max(np.abs(streamed - np.array(fresh))) > 0.1


def test_silero_refuses_a_model_of_another_layout(tmp_path):
    import onnx
    from onnx import TensorProto, helper
    graph = helper.make_graph(
        [helper.make_node('Identity', ['input'], ['output'])], 'not_silero',
        [helper.make_tensor_value_info('input', TensorProto.FLOAT, [1, 512])],
        [helper.make_tensor_value_info('output', TensorProto.FLOAT, [1, 512])])
    path = tmp_path / 'other.onnx'
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid('', 13)])
    model.ir_version = 8   # readable by every ONNX Runtime in use (the robot's too)
    onnx.save(model, path)
    with pytest.raises(ValueError, match='is not a Silero VAD v6 model'):
        SileroVad(path)


@pytest.fixture(scope='module')
def noisy_scene():
    audio, truth = audio_scene.synthesize(audio_scene.speech_azimuths(), seed=3)
    front_left = list(audio_scene.MICROPHONES).index('FRONT_LEFT')
    return audio[front_left], truth


def _segments(vad, signal, utterance_pause_ms=PACKAGED_UTTERANCE_PAUSE_MS, **overrides):
    """The utterances the front end finds in `signal` (48 kHz), and the front end."""
    front_end = SpeechFrontEnd(audio_scene.FS, vad, config(**overrides), 0.001,
                               utterance_pause_ms)
    events = []
    for start in range(0, len(signal), audio_scene.CHUNK_SAMPLES):   # message by message
        events += front_end.push(signal[start:start + audio_scene.CHUNK_SAMPLES]).events
    return [e.segment for e in events if isinstance(e, SegmentEnded)], front_end


def test_front_end_finds_each_sentence_in_fan_noise_without_clipping_its_onset(vad,
                                                                                noisy_scene):
    signal, truth = noisy_scene
    segments, front_end = _segments(vad, signal)
    assert len(segments) == len(truth['segments'])
    for segment, spoken in zip(segments, truth['segments']):
        start_s = (segment.end_sample - len(segment.audio)) / RATE
        end_s = segment.end_sample / RATE
        assert start_s <= spoken['start_s'] - 0.1, spoken     # the onset lies well inside
        assert spoken['end_s'] <= end_s <= spoken['end_s'] + 0.5, spoken
    assert front_end.cost.chunks > 0 and front_end.cost.gated == 0


def test_without_pre_speech_buffer_the_onset_is_clipped(vad, noisy_scene):
    """The counterpart of the test above: the VAD fires after the onset."""
    signal, truth = noisy_scene
    segments, _ = _segments(vad, signal, pre_speech_ms=0)
    starts = [(s.end_sample - len(s.audio)) / RATE for s in segments]
    assert all(start > spoken['start_s'] for start, spoken in zip(starts, truth['segments']))


def test_front_end_gates_quiet_audio_and_finds_nothing_in_noise(vad):
    silence = np.zeros(audio_scene.FS * 2, np.float32)
    segments, front_end = _segments(vad, silence)
    assert segments == [] and front_end.cost.chunks == 0 and front_end.cost.gated > 50
    audio, _ = audio_scene.synthesize(audio_scene.noise_only(6.0), seed=5)
    segments, front_end = _segments(vad, audio[2])
    assert segments == [] and front_end.cost.chunks > 150
