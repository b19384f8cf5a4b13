"""noise_covariance: the robot's noise as the array hears it, learned from what the VAD
calls non-speech or seeded from a recording, and MVDR against it."""

import numpy as np
import pytest

from conftest import needs_fan_recording
from dec_bags import audio_scene
from speech_event.core.beamformer import (MIN_LEARNED_NOISE_S, ArrayBeamformer, ArrayRecorder,
                                          Mvdr)
from speech_event.core.noise_covariance import (NoiseCovariance, NoiseLearner,
                                                NoiseRecordingError)
from speech_event.core.srp_phat import wrap_degrees
from speech_event.core.wav_recording import WavRecording

RATE = 16000
NFFT = 512
POSITIONS = audio_scene.microphone_positions()


def heard_at_16k(audio):
    recorder = ArrayRecorder(4, audio_scene.FS, RATE, audio.shape[1] / audio_scene.FS + 1)
    for start in range(0, audio.shape[1], 4096):
        recorder.push(audio[:, start:start + 4096])
    return recorder.span(0, recorder.end)


def fan(model, seconds, seed):
    audio, _ = audio_scene.synthesize(audio_scene.AudioScenario(seconds, [], fan_model=model),
                                      seed=seed)
    return heard_at_16k(audio)


def coherent_fraction(matrix):
    """The share of the array's noise power in its strongest spatial component, averaged
    over 300-4000 Hz: 1 for one point source, 0.25 for four independent noises."""
    frequencies = np.fft.rfftfreq(NFFT, 1 / RATE)
    band = matrix[(frequencies > 300) & (frequencies < 4000)]
    eigenvalues = np.linalg.eigvalsh(band)
    return float(np.mean(eigenvalues[:, -1] / eigenvalues.sum(axis=1)))


@needs_fan_recording
def test_the_fan_inside_the_head_is_learned_as_one_source_and_a_change_is_followed():
    covariance = NoiseCovariance(4, NFFT, RATE, time_constant_s=1.0)
    assert covariance.matrix() is None
    covariance.observe(fan('in_head', 3.0, seed=1))
    assert covariance.noise_s == pytest.approx(3.0, abs=0.05)
    assert coherent_fraction(covariance.matrix()) > 0.9
    # then the copies (incoherent) for five time constants: the old fan is forgotten
    covariance.observe(fan('copies', 5.0, seed=2))
    assert coherent_fraction(covariance.matrix()) < 0.5


def test_a_recording_seeds_it_as_observing_it_would_and_a_wrong_one_is_named(tmp_path):
    rng = np.random.default_rng(3)
    samples = np.clip(rng.standard_normal((4, 48000 * 2)) * 3000, -32768, 32767).astype(np.int16)
    recording = WavRecording([tmp_path / 'robot.wav'], 4, max_duration_s=10)
    recording.write(samples, 48000)
    recording.close()
    seeded = NoiseCovariance(4, NFFT, RATE, 30.0)
    seeded.seed_from_wav(tmp_path / 'robot.wav')
    observed = NoiseCovariance(4, NFFT, RATE, 30.0)
    from scipy.signal import resample_poly
    observed.observe(resample_poly(samples / 32768.0, 1, 3, axis=1))
    np.testing.assert_allclose(seeded.matrix(), observed.matrix(), rtol=1e-9, atol=1e-12)

    two = WavRecording([tmp_path / 'stereo.wav'], 2, max_duration_s=10)
    two.write(samples[:2], 48000)
    two.close()
    with pytest.raises(NoiseRecordingError, match=r"2 channel\(s\) of 16-bit .* needs 4"):
        seeded.seed_from_wav(tmp_path / 'stereo.wav')
    with pytest.raises(NoiseRecordingError, match='does not exist'):
        seeded.seed_from_wav(tmp_path / 'absent.wav')
    (tmp_path / 'text.wav').write_text('not audio')
    with pytest.raises(NoiseRecordingError, match='not a readable WAV'):
        seeded.seed_from_wav(tmp_path / 'text.wav')


def test_the_learner_takes_only_noise_that_more_noise_has_followed():
    """Chunks of 512 in stream order: 60 noise, 1 speech, 60 noise. What is learned ends
    `settle` before the speech chunk and starts after it; nothing is taken twice."""
    asked = []
    signals = np.random.default_rng(4).standard_normal((4, 121 * 512))

    def span(start, end):
        asked.append((start, end))
        return signals[:, start:end]

    covariance = NoiseCovariance(4, NFFT, RATE, 30.0)
    settle = 8000
    learner = NoiseLearner(covariance, span, settle_samples=settle, batch_samples=4096)
    verdicts = [True] * 60 + [False] + [True] * 60
    for k, is_noise in enumerate(verdicts):
        learner.chunk(k * 512, (k + 1) * 512, is_noise)
    speech_start, speech_end = 60 * 512, 61 * 512
    assert asked
    assert all(end <= speech_start - settle or start >= speech_end for start, end in asked)
    # consecutive batches of one run: the frames go on with the hop, none repeated
    first_run = [a for a in asked if a[1] <= speech_start]
    for (start, end), (next_start, _) in zip(first_run, first_run[1:]):
        frames = (end - start - NFFT) // (NFFT // 2) + 1
        assert next_start == start + frames * (NFFT // 2)
    learned_before = covariance.noise_s
    learner.reset()            # a new stream: positions start again, the matrix stays
    assert covariance.noise_s == learned_before
    learner.chunk(0, 512, True)
    assert covariance.noise_s == learned_before


@needs_fan_recording
def test_mvdr_against_the_learned_fan_beats_the_short_lead_in_and_the_node_uses_it():
    """A request from 60 degrees in the mixed fan (half from inside the head, half the
    copies) at 10 dB with only 0.3 s of lead-in: against the noise of the 3 s before it,
    learned, MVDR finds the speaker and keeps the fan more than 2 dB further down than
    against the lead-in alone (about 3 dB here: 19 frames estimate a 4 x 4 matrix poorly)."""
    utterances = [audio_scene.Utterance('please follow me', 3.5, 60.0)]
    scenario = audio_scene.AudioScenario(6.0, utterances, fan_model='mixed')
    audio, truth = audio_scene.synthesize(scenario, seed=5)
    speech_only, _ = audio_scene.synthesize(
        audio_scene.AudioScenario(6.0, utterances, snr_db=None), seed=5)
    heard, speech = heard_at_16k(audio), heard_at_16k(speech_only)
    start = round(truth['segments'][0]['start_s'] * RATE)
    lead_in = round(0.3 * RATE)
    span = slice(start - lead_in, round(truth['segments'][0]['end_s'] * RATE))
    learned = NoiseCovariance(4, NFFT, RATE, 30.0)
    learned.observe(heard[:, :start - lead_in] - speech[:, :start - lead_in])
    mvdr = Mvdr(POSITIONS, RATE)

    def fan_kept_db(weights):
        fan_part = heard[:, span] - speech[:, span]
        return 10 * np.log10(np.var(mvdr.apply(weights, speech[:, span])[lead_in:])
                             / np.var(mvdr.apply(weights, fan_part)[lead_in:]))

    with_learned, azimuth_deg, _ = mvdr.weights(heard[:, span], lead_in, learned.matrix())
    with_lead_in, _, _ = mvdr.weights(heard[:, span], lead_in)
    assert abs(wrap_degrees(azimuth_deg - 60.0)) <= 5.0
    assert fan_kept_db(with_learned) > fan_kept_db(with_lead_in) + 2.0, \
        (fan_kept_db(with_learned), fan_kept_db(with_lead_in))
    # the node's beamformer: the lead-in until a second of noise is learned, then that
    choice = ArrayBeamformer(POSITIONS, RATE, mvdr=True)
    np.testing.assert_allclose(choice(heard[:, span], lead_in).audio,
                               mvdr.apply(with_lead_in, heard[:, span]), atol=1e-6)
    choice.noise.observe(heard[:, :start - lead_in] - speech[:, :start - lead_in])
    assert choice.noise.noise_s >= MIN_LEARNED_NOISE_S
    np.testing.assert_allclose(choice(heard[:, span], lead_in).audio,
                               mvdr.apply(with_learned, heard[:, span]), atol=1e-6)


def test_digital_silence_as_the_noise_gives_delay_and_sum_not_a_singular_matrix():
    """A muted stretch (zeros) learned or in the lead-in: no inverse exists without the
    floor on the loading; with it the beam is delay-and-sum's (the direction still found)."""
    from speech_event.core.beamformer import DelayAndSum
    rng = np.random.default_rng(9)
    speech = np.zeros((4, RATE * 2))
    frequencies = np.fft.rfftfreq(RATE, 1 / RATE)
    source = np.fft.rfft(rng.standard_normal(RATE))
    source[(frequencies < 300) | (frequencies > 4000)] = 0
    lead = POSITIONS @ np.array([np.cos(np.radians(40.0)), np.sin(np.radians(40.0)), 0]) / 343.0
    speech[:, RATE:] = np.fft.irfft(source[None] * np.exp(2j * np.pi * frequencies * lead[:, None]),
                                    RATE)
    beamformer = ArrayBeamformer(POSITIONS, RATE, mvdr=True)
    heard = beamformer(speech, noise_samples=RATE)            # the lead-in all zeros
    assert np.all(np.isfinite(heard.audio))
    assert abs(wrap_degrees(heard.azimuth_deg - 40.0)) <= 5.0
    beamformer.noise.observe(np.zeros((4, 2 * RATE)))        # learned: silence
    learned = beamformer(speech, noise_samples=RATE)
    steered = DelayAndSum(POSITIONS, RATE).steer(speech, learned.azimuth_deg)
    assert np.corrcoef(learned.audio[RATE:], steered[RATE:])[0, 1] > 0.99
