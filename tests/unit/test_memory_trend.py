"""The soak's memory verdict: a warm-up step passes, a leak fails even before it has grown
5 %, and a soak shorter than the warm-up is judged on what it has."""

import numpy as np
import pytest

from dec_bags.memory_trend import SLOPE_BOUND_PCT_PER_MIN, memory_trend

LOOP_S = 8.0


def _loops(sizes_mb):
    return [(LOOP_S * (k + 1), mb) for k, mb in enumerate(sizes_mb)]


def _warm_up_step_then_flat():
    """The 6-minute soak of issue 30: 641 MB, one 48 MB step between 24 and 32 s, then
    692 -> 697 MB over 40 loops."""
    return _loops([641.0, 641.0, 641.0, 689.0] + list(np.linspace(692.0, 697.0, 41)))


def test_a_warm_up_step_passes_once_warm_is_taken_after_it():
    trend = memory_trend(_warm_up_step_then_flat(), warm_up_s=60.0)
    assert trend.warm_up_s == pytest.approx(64.0)
    assert trend.growth_pct < 1.0
    assert 0 < trend.slope_mb_per_min < 1.0
    assert trend.samples_after_warm_up == 38
    assert trend.healthy


def test_the_same_step_fails_when_warm_is_taken_before_it():
    trend = memory_trend(_warm_up_step_then_flat(), warm_up_s=LOOP_S)
    assert trend.growth_pct > 5.0
    assert not trend.healthy


def test_a_leak_fails_by_its_slope_before_it_has_grown_5_percent():
    leak_pct_per_min = 2 * SLOPE_BOUND_PCT_PER_MIN
    times = np.arange(1, 23) * LOOP_S                    # under 3 minutes
    sizes = 700.0 * (1 + leak_pct_per_min / 100 * times / 60)
    trend = memory_trend(list(zip(times, sizes)), warm_up_s=60.0)
    assert trend.growth_pct < 5.0
    assert trend.slope_pct_per_min == pytest.approx(leak_pct_per_min, rel=0.05)
    assert not trend.healthy


def test_memory_that_comes_and_goes_has_no_slope():
    times = np.arange(1, 76) * LOOP_S
    sizes = 700.0 + 6.0 * np.sin(times / 30.0)
    trend = memory_trend(list(zip(times, sizes)), warm_up_s=60.0)
    assert abs(trend.slope_pct_per_min) < 0.1
    assert trend.healthy


def test_a_soak_shorter_than_the_warm_up_is_judged_from_its_last_loop():
    trend = memory_trend(_loops([650.0, 660.0]), warm_up_s=60.0)
    assert (trend.warm_up_s, trend.warm_mb, trend.growth_pct) == (16.0, 660.0, 0.0)
    assert trend.slope_mb_per_min == 0.0 and trend.samples_after_warm_up == 1


def test_no_sample_is_an_error():
    with pytest.raises(ValueError, match='no memory sample'):
        memory_trend([], warm_up_s=60.0)
