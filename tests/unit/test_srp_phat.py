"""srp_phat: the steered response equals pyroomacoustics' SRP, sources are found all around,
confidence, gating and circular smoothing. Pure functions: no ROS."""

import numpy as np
import pyroomacoustics as pra
import pytest

from audio_signals import FS, PEPPER, incoherent_noise, plane_wave
from speech_event.core.srp_phat import (CircularSmoother, Localizer, SettingsError, SrpPhat,
                                   SrpPhatSettings, wrap_degrees)

WINDOW = 6 * 4096   # the node's default: 6 messages
DEFAULTS = SrpPhatSettings(sample_rate=FS, nfft=1024, angular_resolution=36,
                           freq_range_min=500, freq_range_max=2500)


@pytest.fixture(scope='module')
def srp():
    return SrpPhat(PEPPER.positions, DEFAULTS)


@pytest.mark.parametrize('signals', [plane_wave(130.0, WINDOW), incoherent_noise(WINDOW)],
                         ids=['plane_wave', 'noise'])
def test_steered_response_is_pyroomacoustics_srp(srp, signals):
    spectra = srp.stft(signals.astype(np.float64))   # double precision, to compare closely
    reference = pra.doa.algorithms['SRP'](PEPPER.positions.T, FS, DEFAULTS.nfft,
                                          azimuth=np.radians(srp.azimuths_deg))
    reference.locate_sources(spectra.transpose(0, 2, 1), freq_range=[500, 2500])  # [M, F, S]
    assert np.allclose(srp.steered_response(spectra), reference.grid.values, rtol=1e-9)


@pytest.mark.parametrize('azimuth', [0.0, 15.0, 45.0, 90.0, 105.0, 150.0, 180.0, -165.0,
                                     -135.0, -90.0, -30.0, -5.0])
def test_finds_sources_all_around_between_grid_points(srp, azimuth):
    estimate = srp.locate(plane_wave(azimuth, WINDOW))
    # the grid is 10 degrees apart: 15 degrees would come out as 10 or 20 without refinement
    assert abs(wrap_degrees(estimate.azimuth_deg - azimuth)) < 1.5
    assert estimate.confidence > 0.5


def test_front_and_back_are_told_apart(srp):
    """A single pair cannot tell 30 from 150 degrees; the 2-D array can."""
    front = srp.locate(plane_wave(30.0, WINDOW)).azimuth_deg
    back = srp.locate(plane_wave(150.0, WINDOW)).azimuth_deg
    assert abs(front - 30.0) < 1.5 and abs(back - 150.0) < 1.5


def test_incoherent_noise_has_low_confidence(srp):
    assert srp.locate(incoherent_noise(WINDOW)).confidence < 0.1


def test_azimuths_are_in_minus_180_to_180(srp):
    assert srp.locate(plane_wave(180.0, WINDOW)).azimuth_deg == pytest.approx(180.0, abs=1.5)
    assert list(wrap_degrees([180.0, -180.0, 190.0, 540.0, -90.0, 0.0])) == \
        [180.0, 180.0, -170.0, 180.0, -90.0, 0.0]


def test_a_window_shorter_than_nfft_is_refused(srp):
    with pytest.raises(ValueError, match='fewer than nfft 1024'):
        srp.locate(plane_wave(0.0, 1000))


@pytest.mark.parametrize('changes, named', [
    ({'freq_range_min': 2500, 'freq_range_max': 500}, "'freq_range_min'"),
    ({'freq_range_min': 2500, 'freq_range_max': 2500}, "'freq_range_min'"),
    ({'freq_range_max': 30000}, "'freq_range_max' (30000 Hz) is above the Nyquist"),
    ({'freq_range_min': 500, 'freq_range_max': 510}, 'hold no FFT bin'),
    ({'angular_resolution': 2}, "'angular_resolution'"),
])
def test_unusable_settings_are_refused_naming_the_parameter(changes, named):
    settings = SrpPhatSettings(**dict(DEFAULTS.__dict__, **changes))
    with pytest.raises(SettingsError) as error:
        SrpPhat(PEPPER.positions, settings)
    assert named in str(error.value)


def test_circular_smoothing_wraps_through_180_and_forgets():
    smoother = CircularSmoother(window=3)
    assert smoother.add(170.0) == pytest.approx(170.0)
    assert smoother.add(-170.0) == pytest.approx(180.0)      # not 0: the short way round
    smoother.add(-170.0)
    assert smoother.add(-170.0) == pytest.approx(-170.0)     # 170 has left the window
    smoother.reset()
    assert smoother.add(90.0) == pytest.approx(90.0)


def _localizer(srp, smoothing_window=None):
    return Localizer(srp, intensity_threshold=0.001, confidence_threshold=0.15,
                     smoothing_window=smoothing_window)


def test_quiet_audio_is_gated_before_localization(srp):
    result = _localizer(srp).process(plane_wave(60.0, WINDOW, level=0.0005), True)
    assert result.verdict == 'quiet' and result.estimate is None and result.azimuth_deg is None
    assert result.rms == pytest.approx(0.0005, rel=0.05)


def test_unconfident_estimates_are_discarded(srp):
    result = _localizer(srp).process(incoherent_noise(WINDOW), True)
    assert result.verdict == 'low_confidence' and result.azimuth_deg is None
    assert result.estimate.confidence < 0.15


def test_accepted_estimates_are_smoothed_until_the_sound_stops(srp):
    localizer = _localizer(srp, smoothing_window=5)
    first = localizer.process(plane_wave(10.0, WINDOW, seed=1), False)
    second = localizer.process(plane_wave(50.0, WINDOW, seed=2), True)
    assert first.verdict == second.verdict == 'accepted'
    assert first.azimuth_deg == pytest.approx(first.estimate.azimuth_deg)
    assert second.azimuth_deg == pytest.approx(30.0, abs=1.5)  # mean of 10 and 50
    assert second.estimate.azimuth_deg == pytest.approx(50.0, abs=1.5)
    # a rejected window ends the sound event: smoothing starts over
    assert localizer.process(incoherent_noise(WINDOW), True).verdict == 'low_confidence'
    assert localizer.process(plane_wave(-100.0, WINDOW), True).azimuth_deg == \
        pytest.approx(-100.0, abs=1.5)
    # so does a break in the audio
    assert localizer.process(plane_wave(120.0, WINDOW), False).azimuth_deg == \
        pytest.approx(120.0, abs=1.5)
