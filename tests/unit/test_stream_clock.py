"""stream_clock: sample times from arrival stamps with jitter and late bursts, and gaps only
where samples are really missing; and the generator's naoqi-like stamps it is judged on."""

import numpy as np
import pytest

from dec_bags.audio_stamps import arrival_stamps
from speech_event.core.stream_clock import StreamClock

FS = 48000
CHUNK = 4096
CHUNK_S = CHUNK / FS
START_NS = 1_700_000_000 * 10**9


def _first_sample_ns(k):
    return START_NS + round(k * CHUNK_S * 1e9)


def _readings(stamps, clock=None):
    clock = clock or StreamClock(FS)
    return [clock.observe(stamp, CHUNK) for stamp in stamps]


def test_naoqi_like_stamps_come_late_in_bursts_but_never_early():
    stamps = np.array(arrival_stamps(2000, CHUNK_S, START_NS, 'naoqi', seed=1))
    ends = np.array([_first_sample_ns(k + 1) for k in range(2000)])
    delay_ms = (stamps - ends) / 1e6
    assert delay_ms.min() >= 2.0 and np.median(delay_ms) < 8.0
    assert delay_ms.max() > 100.0                       # late bursts
    arrival_gaps_ms = np.diff(stamps) / 1e6
    assert (arrival_gaps_ms < 1.0).sum() >= 10          # buffers back to back in a burst
    assert np.all(arrival_gaps_ms > 0)
    exact = arrival_stamps(5, CHUNK_S, START_NS, 'exact')
    assert exact == [_first_sample_ns(k + 1) for k in range(5)]


@pytest.mark.parametrize('seed', range(5))
def test_arrival_stamps_give_the_sample_times_within_a_few_ms_and_no_gap(seed):
    stamps = arrival_stamps(3000, CHUNK_S, START_NS, 'naoqi', seed=seed)
    readings = _readings(stamps)
    assert [r for r in readings if r.gap] == []
    errors_ms = np.array([(r.start_ns - _first_sample_ns(k)) / 1e6
                          for k, r in enumerate(readings)])
    # after the first buffers (the first one may have been late itself)
    assert np.abs(errors_ms[10:]).max() < 10.0
    assert np.median(np.abs(errors_ms[10:])) < 4.0


def test_lost_messages_are_a_gap_of_their_length_and_the_buffers_after_are_retimed():
    stamps = arrival_stamps(100, CHUNK_S, START_NS, 'exact')
    lost = stamps[:40] + stamps[43:]                    # three messages never arrive
    readings = _readings(lost)
    gaps = [(k, r.gap) for k, r in enumerate(readings) if r.gap]
    assert len(gaps) == 1
    k, gap = gaps[0]
    assert gap.missing_s == pytest.approx(3 * CHUNK_S, abs=1e-3)
    assert 40 < k <= 47 and gap.retimed_buffers == k - 40   # confirmed a few buffers later
    # from the confirmation on, buffers are timed as recorded
    for j in range(k, len(lost)):
        assert readings[j].start_ns == pytest.approx(_first_sample_ns(j + 3), abs=1e6)


def test_a_gap_is_found_in_jittered_stamps_too():
    stamps = arrival_stamps(200, CHUNK_S, START_NS, 'naoqi', seed=7)
    lost = stamps[:120] + stamps[130:]
    gaps = [r.gap for r in _readings(lost) if r.gap]
    assert len(gaps) == 1 and gaps[0].missing_s == pytest.approx(10 * CHUNK_S, abs=0.01)


def test_a_late_burst_is_not_a_gap():
    stamps = arrival_stamps(60, CHUNK_S, START_NS, 'exact')
    held_ns = 400 * 10**6                     # buffer 30 held up 400 ms, 4 more behind it
    burst = stamps[:30] + [stamps[30] + held_ns + k * 10**5 for k in range(5)] + stamps[35:]
    readings = _readings(burst)
    assert not any(r.gap for r in readings)
    # timed as recorded, within what the envelope may drift up while all come late
    assert all(r.start_ns == pytest.approx(_first_sample_ns(k), abs=1e6)
               for k, r in enumerate(readings))


def test_samples_counted_twice_are_a_negative_gap_at_once():
    stamps = arrival_stamps(30, CHUNK_S, START_NS, 'exact')
    clock = StreamClock(FS)
    assert all(r.gap is None for r in _readings(stamps[:20], clock))
    gap = clock.observe(stamps[20], 2 * CHUNK).gap    # a repeated buffer's worth more
    assert gap is not None and clock.observe(stamps[21], CHUNK).gap is None
    assert gap.missing_s == pytest.approx(-CHUNK_S, abs=1e-3) and gap.retimed_buffers == 0


def test_a_driver_restarted_on_an_earlier_clock_is_a_negative_gap_at_once():
    """naoqi_driver respawned, its stamps 100 s back: declared at once, so that the nodes
    start the stream over (speech_localization waited 100 s of stamps for its next window)."""
    stamps = arrival_stamps(30, CHUNK_S, START_NS, 'exact')
    clock = StreamClock(FS)
    assert all(r.gap is None for r in _readings(stamps[:20], clock))
    gap = clock.observe(stamps[20] - 100 * 10**9, CHUNK).gap
    assert gap is not None and gap.missing_s == pytest.approx(-100.0, abs=0.01)
    assert clock.observe(stamps[21] - 100 * 10**9, CHUNK).gap is None


def test_a_sound_card_clock_off_nominal_is_followed_without_gaps():
    for ppm in (-300.0, 300.0):
        period_s = CHUNK_S * (1 + ppm * 1e-6)
        stamps = [START_NS + round((k + 1) * period_s * 1e9) for k in range(3000)]   # 4 min
        readings = _readings(stamps)
        assert not any(r.gap for r in readings), ppm
        last_true_ns = START_NS + round(2999 * period_s * 1e9)
        assert abs(readings[-1].start_ns - last_true_ns) < 2e6, ppm


def test_reset_forgets_the_stream():
    clock = StreamClock(FS)
    _readings(arrival_stamps(10, CHUNK_S, START_NS, 'exact'), clock)
    clock.reset()
    later = START_NS + 3600 * 10**9
    first = clock.observe(later + round(CHUNK_S * 1e9), CHUNK)
    assert first.gap is None and first.start_ns == pytest.approx(later, abs=1000)
