"""The noise profile tool and the denoiser: the profile the tool writes is the one the
denoiser reads, its notches sit on Pepper's fan harmonics, and denoising raises the SNR of a
sentence in the fan's noise."""

import subprocess

import numpy as np
import pytest
from scipy.signal import resample_poly

from conftest import WORKSPACE, needs_fan_recording
from dec_bags import audio_scene
from dec_bags.generate import SCENARIOS, write_bag
from speech_event.core.noise_profile import (NoiseProfileError, compute_noise_profile,
                                        load_noise_profile, save_noise_profile)
from speech_event.core.speech_event_denoiser import SpeechDenoiser

MAKE_PROFILE = WORKSPACE / 'scripts' / 'make_noise_profile'
COMMITTED_PROFILE = WORKSPACE / 'speech_event' / 'data' / 'noise_profile.npy'
FAN = audio_scene.FAN_NOISE_PATH
RATE = 16000


def fan_noise_16k(seconds, offset=0):
    fan = np.load(FAN)
    fan = resample_poly(fan - fan.mean(), 1, 3)
    return fan[(np.arange(int(seconds * RATE)) + offset) % len(fan)]


def make_profile(*args):
    return subprocess.run([str(MAKE_PROFILE), *map(str, args)], capture_output=True, text=True,
                          timeout=120)


@needs_fan_recording
def test_the_tool_writes_what_the_denoiser_reads_with_notches_on_the_fan_harmonics(tmp_path):
    result = make_profile('--npy', FAN, '--rate', 48000, '--out', tmp_path / 'profile.npy')
    assert result.returncode == 0, result.stderr
    profile = load_noise_profile(tmp_path / 'profile.npy', RATE)
    notches = SpeechDenoiser(profile, 0.5).notch_hz
    # Pepper's fan: fundamental near 182-187 Hz and its third harmonic near 545 Hz
    assert any(178 <= f <= 192 for f in notches) and any(538 <= f <= 556 for f in notches)
    assert 'tones (notched) at' in result.stdout


@needs_fan_recording
def test_the_committed_profile_is_the_fan_recording_s():
    committed = load_noise_profile(COMMITTED_PROFILE, RATE)
    derived = compute_noise_profile(fan_noise_16k(1.0), RATE)
    np.testing.assert_allclose(committed.amplitude, derived.amplitude, rtol=1e-3, atol=1e-9)


def test_the_tool_reads_a_bag_of_audio_buffers(tmp_path):
    bag = write_bag(SCENARIOS['noise_only'](), tmp_path)
    result = make_profile('--bag', bag, '--channel', 2, '--out', tmp_path / 'from_bag.npy')
    assert result.returncode == 0, result.stderr
    profile = load_noise_profile(tmp_path / 'from_bag.npy', RATE)
    # fan noise at about -40 dBFS: its density integrates to that level
    level_db = 10 * np.log10(np.sum(profile.psd) * profile.frequencies[1])
    assert -46 < level_db < -36


@pytest.mark.parametrize('table, complaint', [
    (np.zeros((3, 100), np.float32), 'has shape'),
    (np.zeros(100, np.float32), 'has shape'),
    (np.stack([np.linspace(0, 24000, 100), np.ones(100)]).astype(np.float32), 'describes 48000 Hz'),
    (np.stack([np.linspace(5, 8000, 100), np.ones(100)]).astype(np.float32), 'evenly spaced'),
    (np.stack([np.linspace(0, 8000, 100), -np.ones(100)]).astype(np.float32), '>= 0'),
])
def test_a_profile_of_the_wrong_shape_or_rate_is_refused_by_name(tmp_path, table, complaint):
    path = tmp_path / 'bad_profile.npy'
    np.save(path, table)
    with pytest.raises(NoiseProfileError, match=complaint) as error:
        load_noise_profile(path, RATE)
    assert str(path) in str(error.value)


def test_a_missing_profile_names_the_tool(tmp_path):
    with pytest.raises(NoiseProfileError, match='make_noise_profile'):
        load_noise_profile(tmp_path / 'nowhere.npy', RATE)


def _hagerman_snr_db(denoiser, speech, noise):
    """Output SNR of a non-linear process (Hagerman and Olofsson): with y+ = f(s + n) and
    y- = f(s - n), the speech is (y+ + y-) / 2 and the noise (y+ - y-) / 2."""
    plus, minus = denoiser(speech + noise), denoiser(speech - noise)
    return 10 * np.log10(np.sum((plus + minus) ** 2) / np.sum((plus - minus) ** 2))


@needs_fan_recording
@pytest.mark.parametrize('noise_alpha', [0.0, 0.5])
def test_denoising_raises_the_snr_of_a_sentence_in_fan_noise(noise_alpha):
    profile = compute_noise_profile(fan_noise_16k(1.0), RATE)
    denoiser = SpeechDenoiser(profile, noise_alpha)
    for k in range(40):                      # the rolling estimate, from non-speech audio
        denoiser.observe_noise(fan_noise_16k(512 / RATE, offset=2000 + 512 * k))
    speech = resample_poly(audio_scene.speak('please bring me a glass of water'), 1, 3)
    speech = np.concatenate([np.zeros(4000), speech, np.zeros(4000)])
    speech *= 10 ** (-30 / 20) / np.sqrt(np.mean(speech ** 2))
    noise = fan_noise_16k(len(speech) / RATE, offset=777)
    noise *= 10 ** (-40 / 20) / np.sqrt(np.mean(noise ** 2))              # 10 dB SNR
    snr_in = 10 * np.log10(np.sum(speech ** 2) / np.sum(noise ** 2))
    assert _hagerman_snr_db(denoiser, speech, noise) > snr_in + 4.0
    cleaned = denoiser(speech)
    # ... while the speech itself keeps its level
    assert abs(10 * np.log10(np.sum(cleaned ** 2) / np.sum(speech ** 2))) < 2.0


def test_segments_too_short_to_filter_pass_unchanged():
    profile = compute_noise_profile(np.random.default_rng(0).standard_normal(RATE), RATE)
    short = np.random.default_rng(1).standard_normal(500).astype(np.float32)
    np.testing.assert_array_equal(SpeechDenoiser(profile, 0.5)(short), short)


def test_profiles_round_trip_through_a_file(tmp_path):
    profile = compute_noise_profile(np.random.default_rng(0).standard_normal(RATE), RATE)
    save_noise_profile(profile, tmp_path / 'p.profile')     # any name, no .npy appended
    loaded = load_noise_profile(tmp_path / 'p.profile', RATE)
    np.testing.assert_array_equal(loaded.amplitude, profile.amplitude)
    with pytest.raises(NoiseProfileError, match='too little'):
        compute_noise_profile(np.zeros(100), RATE)
