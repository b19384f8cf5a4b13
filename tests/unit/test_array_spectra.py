"""The array spectra shared by SRP-PHAT, the learned noise, MVDR and the whitened response:
framing, covariance, far-field leads and phases, a response's peak and confidence."""

import numpy as np
import pytest

from speech_event.core.array_spectra import (far_field_leads, hann, peak_confidence,
                                             spatial_covariance, steering_vectors, stft)


def test_half_overlapping_hann_frames_inside_the_signal_sum_to_one():
    window = hann(8, np.float64)
    assert window[:4] + window[4:] == pytest.approx(np.ones(4))
    signals = np.arange(40, dtype=float).reshape(2, 20)
    spectra = stft(signals, window)
    assert spectra.shape == (2, 4, 5)                 # frames at 0, 4, 8, 12
    assert spectra[1, 2] == pytest.approx(np.fft.rfft(signals[1, 8:16] * window))
    assert stft(signals[:, :7], window).shape == (2, 0, 5)


def test_the_covariance_of_one_source_is_rank_one_and_hermitian():
    rng = np.random.default_rng(0)
    source = rng.standard_normal((1, 50, 3)) + 1j * rng.standard_normal((1, 50, 3))
    gains = np.array([1.0, 0.5j, -2.0])[:, None, None]
    covariance = spatial_covariance(gains * source)            # [bins, mics, mics]
    assert covariance.shape == (3, 3, 3)
    assert np.allclose(covariance, covariance.conj().transpose(0, 2, 1))
    assert np.linalg.matrix_rank(covariance[0]) == 1


def test_a_source_ahead_reaches_the_front_microphone_first_by_its_distance():
    positions = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0], [0.0, 0.05, 0.0]])
    leads = far_field_leads(positions, [0.0, 90.0], 343.0)
    assert leads[0] == pytest.approx([0.05 / 343, -0.05 / 343, 0.0])
    assert leads[1] == pytest.approx([0.0, 0.0, 0.05 / 343])
    phases = steering_vectors(np.array([0.0, 1000.0]), leads)
    assert phases.shape == (2, 2, 3)
    assert phases[0, 1, 0] == pytest.approx(np.exp(2j * np.pi * 1000.0 * 0.05 / 343))


def test_the_peak_and_its_confidence_over_the_mean():
    assert peak_confidence(np.array([1.0, 1.0, 4.0, 2.0])) == (2, pytest.approx(1.0))
