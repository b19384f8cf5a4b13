"""beamformer: the array's audio by stream position (as the front end numbers it), the
speaker's direction from an utterance, and the SNR delay-and-sum gains against noise that
differs between microphones; then the whole path on a generated scene's microphones."""

import numpy as np
import pytest

from conftest import needs_fan_recording
from dec_bags import audio_scene
from speech_event.core.beamformer import ArrayRecorder, DelayAndSum
from speech_event.core.srp_phat import wrap_degrees
from speech_event.core.streaming_resampler import StreamingResampler

RATE = 16000
POSITIONS = audio_scene.microphone_positions()


def plane_wave(azimuth_deg, n, rng):
    """Band-limited noise from a far source at `azimuth_deg`, as each microphone hears it
    (each earlier by its projection on the direction), [microphones, n] at RATE."""
    source = np.fft.rfft(rng.standard_normal(n))
    frequencies = np.fft.rfftfreq(n, 1 / RATE)
    source[(frequencies < 300) | (frequencies > 4000)] = 0
    azimuth = np.radians(azimuth_deg)
    lead = POSITIONS @ np.array([np.cos(azimuth), np.sin(azimuth), 0.0]) / 343.0
    return np.fft.irfft(source[None] * np.exp(2j * np.pi * frequencies * lead[:, None]), n)


def request_from_60_degrees(duration_s, onset_s, fan_model, seed):
    """'please follow me' from 60 degrees in the fan at 10 dB, through an ArrayRecorder, and
    the same speech without the fan: (recorder, clean recorder, truth)."""
    utterances = [audio_scene.Utterance('please follow me', onset_s, 60.0)]
    audio, truth = audio_scene.synthesize(
        audio_scene.AudioScenario(duration_s, utterances, fan_model=fan_model), seed=seed)
    speech_only, _ = audio_scene.synthesize(
        audio_scene.AudioScenario(duration_s, utterances, snr_db=None), seed=seed)
    recorder, clean = ArrayRecorder(4, 48000, RATE, 5.0), ArrayRecorder(4, 48000, RATE, 5.0)
    for start in range(0, audio.shape[1], 4096):
        recorder.push(audio[:, start:start + 4096])
        clean.push(speech_only[:, start:start + 4096])
    return recorder, clean, truth


def test_the_recorder_gives_back_any_span_as_the_front_end_numbers_it():
    rng = np.random.default_rng(1)
    signals = rng.standard_normal((4, 48000 * 2)).astype(np.float32)
    recorder = ArrayRecorder(4, 48000, RATE, capacity_s=5.0)
    reference = StreamingResampler(48000, RATE)        # the front end's, for channel 2
    resampled = []
    for start in range(0, signals.shape[1], 4096):
        recorder.push(signals[:, start:start + 4096])
        resampled.append(reference.process(signals[2, start:start + 4096]))
    resampled = np.concatenate(resampled)
    span = recorder.span(5000, 20000)
    assert span.shape == (4, 15000)
    np.testing.assert_array_equal(span[2], resampled[5000:20000])
    assert recorder.span(5000, len(resampled) + 1) is None       # not yet heard


def test_the_recorder_forgets_old_audio_and_spans_with_a_missing_microphone():
    recorder = ArrayRecorder(4, 48000, RATE, capacity_s=1.0)
    block = np.ones((4, 4800), np.float32)
    for _ in range(20):                                          # 2 s
        recorder.push(block)
    assert recorder.span(0, 1600) is None                        # older than 1 s
    assert recorder.span(RATE, 2 * RATE - 100) is not None
    recorder.push(np.zeros((4, 4800), np.float32), complete=False)
    assert recorder.span(2 * RATE - 3200, 2 * RATE + 800) is None
    assert recorder.span(2 * RATE - 8000, 2 * RATE - 100) is not None   # before it: whole
    recorder.reset()
    assert recorder.span(0, 1) is None


@pytest.mark.parametrize('azimuth_deg', [0.0, 50.0, 135.0, -100.0])
def test_the_speaker_is_found_and_the_incoherent_noise_averaged_down(azimuth_deg):
    rng = np.random.default_rng(int(azimuth_deg) + 180)
    n = RATE * 2
    speech = plane_wave(azimuth_deg, n, rng)
    noise = rng.standard_normal((4, n)) * np.std(speech)         # 0 dB at every microphone
    beamformer = DelayAndSum(POSITIONS, RATE)
    heard = beamformer(speech + noise)
    assert abs(wrap_degrees(heard.azimuth_deg - azimuth_deg)) < 5.0
    kept_speech = beamformer.steer(speech, heard.azimuth_deg)
    kept_noise = beamformer.steer(noise, heard.azimuth_deg)
    np.testing.assert_allclose(kept_speech + kept_noise, heard.audio, atol=1e-4)
    snr_gain_db = 10 * np.log10(np.var(kept_speech) / np.var(kept_noise))
    # four independent noises averaged: +6 dB, less the speech lost to a steering error
    assert snr_gain_db > 5.0


@needs_fan_recording
def test_a_generated_request_is_steered_at_its_speaker_and_heard_louder_than_the_fan():
    """A request from 60 degrees in Pepper's fan noise (its copies, as the bags have them):
    the direction within 5 degrees, the fan 4 dB further down than at front-left."""
    recorder, clean, truth = request_from_60_degrees(3.0, 0.5, 'copies', seed=3)
    span = (round(truth['segments'][0]['start_s'] * RATE), round(truth['segments'][0]['end_s']
                                                               * RATE))
    beamformer = DelayAndSum(POSITIONS, RATE)
    heard = beamformer(recorder.span(*span))
    assert abs(wrap_degrees(heard.azimuth_deg - 60.0)) < 5.0
    front_left = list(audio_scene.MICROPHONES).index('FRONT_LEFT')
    speech = clean.span(*span)
    fan = recorder.span(*span) - speech

    def snr_db(signal, noise):
        return 10 * np.log10(np.var(signal) / np.var(noise))

    beamformed_snr = snr_db(beamformer.steer(speech, heard.azimuth_deg),
                            beamformer.steer(fan, heard.azimuth_deg))
    assert beamformed_snr > snr_db(speech[front_left], fan[front_left]) + 4.0


@needs_fan_recording
def test_the_fan_inside_the_head_is_one_source_that_averaging_keeps():
    """audio_scene's fan models: the copies are incoherent across the array, the in-head fan
    coherent; delay-and-sum towards a speaker at 30 degrees averages the copies down by 6 dB
    and the in-head fan by about 4 (its 1.7-3.4 kHz energy arrives with other delays than
    the speaker's): less, which issue 24's MVDR is for."""
    from scipy.signal import coherence

    front_left, rear_right = (list(audio_scene.MICROPHONES).index(name)
                              for name in ('FRONT_LEFT', 'REAR_RIGHT'))
    beamformer = DelayAndSum(POSITIONS, audio_scene.FS)
    results = {}
    for model in ('copies', 'in_head'):
        fan, truth = audio_scene.synthesize(audio_scene.AudioScenario(
            2.0, [], fan_model=model), seed=2)
        frequencies, msc = coherence(fan[front_left], fan[rear_right], fs=audio_scene.FS,
                                     nperseg=1024)
        band = (frequencies > 300) & (frequencies < 4000)
        steered = beamformer.steer(fan, 30.0)
        results[model] = (float(msc[band].mean()),
                          10 * np.log10(np.var(fan[front_left]) / np.var(steered)))
        assert truth['noise'].startswith('pepper_fan')
    assert results['copies'][0] < 0.1 and results['in_head'][0] > 0.9, results
    assert results['copies'][1] > 5.0 and results['in_head'][1] < results['copies'][1] - 1.0, \
        results



@needs_fan_recording
def test_mvdr_finds_the_speaker_past_the_fan_inside_the_head_and_nulls_the_fan():
    """A request from 60 degrees with the in-head fan at 10 dB SNR, the utterance's first
    0.8 s noise only (its pre-speech buffer): SRP-PHAT's loudest direction is the fan's,
    MVDR's whitened response the speaker's, and MVDR's weights give a far better SNR than
    delay-and-sum steered at the right direction."""
    from speech_event.core.beamformer import ArrayBeamformer, Mvdr

    recorder, clean, truth = request_from_60_degrees(4.0, 1.3, 'in_head', seed=4)
    lead_in = round(0.8 * RATE)
    span = (round(truth['segments'][0]['start_s'] * RATE) - lead_in,
            round(truth['segments'][0]['end_s'] * RATE))
    heard, speech = recorder.span(*span), clean.span(*span)
    fan = heard - speech
    assert abs(wrap_degrees(DelayAndSum(POSITIONS, RATE)(heard).azimuth_deg - 60.0)) > 30.0
    mvdr = Mvdr(POSITIONS, RATE)
    weights, azimuth_deg, _ = mvdr.weights(heard, lead_in)
    assert abs(wrap_degrees(azimuth_deg - 60.0)) <= 5.0

    def snr_db(speech_part, fan_part):
        return 10 * np.log10(np.var(speech_part[lead_in:]) / np.var(fan_part[lead_in:]))

    steer = DelayAndSum(POSITIONS, RATE).steer
    mvdr_snr = snr_db(mvdr.apply(weights, speech), mvdr.apply(weights, fan))
    delay_and_sum_snr = snr_db(steer(speech, 60.0), steer(fan, 60.0))
    assert mvdr_snr > delay_and_sum_snr + 10.0, (mvdr_snr, delay_and_sum_snr)
    # the node's choice: MVDR with a lead-in, none (one microphone) without one
    choice = ArrayBeamformer(POSITIONS, RATE, mvdr=True)
    np.testing.assert_allclose(choice(heard, lead_in).audio, mvdr.apply(weights, heard),
                               atol=1e-6)
    assert choice(heard, 100) is None
    assert ArrayBeamformer(POSITIONS, RATE, mvdr=False)(heard, 100).azimuth_deg == \
        DelayAndSum(POSITIONS, RATE)(heard).azimuth_deg
