"""When the samples of an audio stream were recorded, from buffers stamped on arrival.

naoqi_driver stamps each AudioBuffer with the time it reached the driver (`Time::now()`),
not with the time of its first sample: a stamp lags the buffer's last sample by a transport
delay that jitters by a few to tens of ms, and now and then several buffers come late
together (a burst). The sample count is exact, though. StreamClock counts the samples and
fits the stamps to them: a buffer can arrive late but never early, so the lower envelope of
(stamp - nominal time of the buffer's end) is the stream's clock offset. The envelope
follows a lower value at once and rises by at most `max_drift` (the sound card's clock
against the system's), so late buffers hardly move it.

A buffer later than the envelope by more than `tolerance_s` is either late or follows lost
samples, and only what comes next can tell: late buffers catch up, while after lost samples
every buffer stays late by the same amount. So a gap is declared once the stream has run on
for `confirm_s` (by its stamps) with every buffer late; its size is the least lateness seen
meanwhile, and the buffers since it began are to be re-timed by the caller. A buffer earlier
than the envelope by more than `tolerance_s` (samples counted twice, the clock stepped back)
is a negative gap, declared at once; in the stream's first `confirm_s`, when the envelope
may still come from a late first buffer, it only lowers the envelope.

Plain Python: the nodes pass stamps and sample counts in, and get sample times out.
"""

from dataclasses import dataclass
from typing import Optional

# Lost audio comes in whole messages (4096 samples, 85 ms at 48 kHz): far above this.
GAP_TOLERANCE_S = 0.02
# Late bursts catch up in one go; lost audio leaves the stream late for good.
GAP_CONFIRMATION_S = 0.5
# Sound card clocks are within about 100 ppm of nominal.
MAX_CLOCK_DRIFT = 5e-4


@dataclass(frozen=True)
class Gap:
    missing_s: float       # audio missing before the gap (negative: samples counted twice)
    retimed_buffers: int   # buffers before this one, already timed, that came after the gap


@dataclass(frozen=True)
class ClockReading:
    start_ns: int              # time of the buffer's first sample
    gap: Optional[Gap] = None  # declared with this buffer


@dataclass
class _Lateness:
    first_stamp_ns: int
    least_ns: int
    buffers: int


class StreamClock:

    def __init__(self, sample_rate: int, tolerance_s: float = GAP_TOLERANCE_S,
                 confirm_s: float = GAP_CONFIRMATION_S, max_drift: float = MAX_CLOCK_DRIFT):
        self._rate = sample_rate
        self._tolerance_ns = round(tolerance_s * 1e9)
        self._confirm_ns = round(confirm_s * 1e9)
        self._max_drift = max_drift
        self.reset()

    def reset(self) -> None:
        """A new stream (processing resumed): nothing is known of its timing."""
        self._samples = 0                          # counted so far
        self._offset_ns: Optional[int] = None      # stamp - nominal time of the buffer's end
        self._first_stamp_ns = 0
        self._last_stamp_ns = 0
        self._late: Optional[_Lateness] = None     # buffers late since this one

    def observe(self, stamp_ns: int, n_samples: int) -> ClockReading:
        """Take the next buffer: its arrival stamp and its number of samples (per channel)."""
        start_ns = self._nominal_ns(self._samples)
        self._samples += n_samples
        offset_ns = stamp_ns - self._nominal_ns(self._samples)
        if self._offset_ns is None:
            self._offset_ns, self._first_stamp_ns = offset_ns, stamp_ns
            self._last_stamp_ns = stamp_ns
            return ClockReading(offset_ns + start_ns)
        envelope_ns = self._offset_ns + round(
            self._max_drift * max(0, stamp_ns - self._last_stamp_ns))
        # run for confirm_s by its stamps so far (a stamp before the first one, from a driver
        # that restarted on an earlier clock, is no reason to count the stream as young)
        warmed_up = self._last_stamp_ns - self._first_stamp_ns >= self._confirm_ns
        self._last_stamp_ns = max(self._last_stamp_ns, stamp_ns)
        lateness_ns = offset_ns - envelope_ns
        gap = None
        if lateness_ns > self._tolerance_ns:
            # held while buffers come late: they tell nothing of the drift
            envelope_ns = self._offset_ns
            gap = self._late_buffer(stamp_ns, offset_ns - envelope_ns)
            if gap is not None:
                envelope_ns += round(gap.missing_s * 1e9)
        else:
            self._late = None
            if lateness_ns < -self._tolerance_ns and warmed_up:
                gap = Gap(lateness_ns / 1e9, 0)
            envelope_ns = min(envelope_ns, offset_ns)
        self._offset_ns = envelope_ns
        return ClockReading(envelope_ns + start_ns, gap)

    def _late_buffer(self, stamp_ns: int, lateness_ns: int) -> Optional[Gap]:
        late = self._late
        if late is None:
            self._late = _Lateness(stamp_ns, lateness_ns, 1)
            return None
        late.least_ns = min(late.least_ns, lateness_ns)
        late.buffers += 1
        if stamp_ns - late.first_stamp_ns < self._confirm_ns:
            return None
        self._late = None
        return Gap(late.least_ns / 1e9, late.buffers - 1)

    def _nominal_ns(self, samples: int) -> int:
        return samples * 1_000_000_000 // self._rate
