"""audio_input: AudioBuffer payloads to per-microphone signals, the checks that name what is
wrong with a buffer, and the windows of audio the localizer analyses."""

import numpy as np
import pytest

from audio_signals import CHANNEL_MAP, CHUNK, FS, PEPPER, interleave, plane_wave
from speech_event.core.audio_input import (AudioChunk, AudioFormatError, WindowScheduler,
                                      decode_buffer, deinterleave, microphone_ids, rms)

START_NS = 1_700_000_000 * 10**9
CHUNK_NS = CHUNK * 10**9 // FS


def _decode(data, channel_map=CHANNEL_MAP, rate=FS):
    return decode_buffer(data, channel_map, rate, PEPPER.channels, FS)


def test_channels_come_out_in_the_order_asked_for_whatever_the_interleaving():
    signals = plane_wave(40.0, CHUNK)
    for channel_map in (CHANNEL_MAP, [0, 2, 3, 5], [5, 3, 2, 0]):
        samples = _decode(interleave(signals, channel_map), channel_map)
        assert samples.dtype == np.float32 and samples.shape == (4, CHUNK)
        assert np.allclose(samples, signals, atol=1 / 32768)
    chunk = AudioChunk(samples, FS, START_NS)
    assert chunk.duration_s == pytest.approx(CHUNK / FS)
    assert chunk.end_ns == START_NS + round(CHUNK / FS * 1e9)


def test_naoqi_drivers_second_labelling_names_the_same_microphones():
    """naoqi_driver2 labels the same ALAudioDevice buffer [0, 2, 1, 4] on a robot whose
    micro version is 0 (src/event/audio.cpp): read as [3, 5, 0, 2], not as other ids."""
    signals = plane_wave(40.0, CHUNK)
    payload = interleave(signals, CHANNEL_MAP)
    assert microphone_ids([0, 2, 1, 4]) == [3, 5, 0, 2] == microphone_ids(CHANNEL_MAP)
    assert np.array_equal(_decode(payload, [0, 2, 1, 4]), _decode(payload, CHANNEL_MAP))


def test_a_labelling_of_neither_kind_is_refused_naming_it_and_both_of_the_drivers():
    with pytest.raises(AudioFormatError) as error:
        _decode(np.zeros(4 * CHUNK, np.int16), [0, 1, 2, 4])
    assert str(error.value) == (
        'audio buffer lacks channel(s) [3, 5] (channel_map [0, 1, 2, 4]; naoqi_driver sends '
        '[3, 5, 0, 2] or [0, 2, 1, 4]); skipped')


def test_deinterleave_keeps_the_int16_samples_exactly():
    data = np.arange(-8, 8, dtype=np.int16)   # 4 frames of channels [3, 5, 0, 2]
    pcm = deinterleave(data, CHANNEL_MAP, [0, 2, 3, 5])
    assert pcm.dtype == np.int16
    assert pcm.tolist() == [[-6, -2, 2, 6], [-5, -1, 3, 7], [-8, -4, 0, 4], [-7, -3, 1, 5]]


@pytest.mark.parametrize('data, channel_map, rate, message', [
    (np.zeros(16, np.int16), CHANNEL_MAP, 16000, 'audio at 16000 Hz, expected 48000 Hz'),
    (np.zeros(0, np.int16), CHANNEL_MAP, FS, 'empty audio buffer'),
    (np.zeros(4 * CHUNK - 3, np.int16), CHANNEL_MAP, FS,
     'not a whole number of 4-channel frames (truncated?)'),
    (np.zeros(3 * CHUNK, np.int16), [3, 5, 0], FS, 'lacks channel(s) [2]'),
    (np.zeros(16, np.int16), [], FS, 'empty channel_map'),
], ids=['wrong_rate', 'empty', 'truncated', 'three_channels', 'no_channel_map'])
def test_unusable_buffers_are_refused_naming_the_problem(data, channel_map, rate, message):
    with pytest.raises(AudioFormatError) as error:
        _decode(data, channel_map, rate)
    assert message in str(error.value)


def _chunk(index, stamp_ns=None, value=0.0):
    samples = np.full((4, CHUNK), value, np.float32)
    return AudioChunk(samples, FS, START_NS + index * CHUNK_NS if stamp_ns is None else stamp_ns)


def test_rms_is_full_scale_relative():
    assert rms(np.full((4, 100), 0.5, np.float32)) == pytest.approx(0.5)
    assert rms(np.zeros((4, 0))) == 0.0


def test_windows_come_at_the_update_rate_in_audio_time():
    scheduler = WindowScheduler(window_samples=6 * CHUNK, period_s=0.5)
    windows = [(k, w) for k in range(60) if (w := scheduler.add(_chunk(k, value=k))) is not None]
    first_index, first = windows[0]
    assert first_index == 5                                     # once 6 messages are in
    assert first.samples.shape == (4, 6 * CHUNK)
    assert first.samples[0, ::CHUNK].tolist() == [0, 1, 2, 3, 4, 5]
    assert (first.start_ns, first.end_ns) == (_chunk(0).stamp_ns, _chunk(5).end_ns)
    assert first.centre_ns == (first.start_ns + first.end_ns) // 2
    assert not first.continues_previous and all(w.continues_previous for _, w in windows[1:])
    # 60 messages are 5.12 s: windows end at 0.512 s and then every 0.5 s on average
    ends_s = np.array([(w.end_ns - START_NS) / 1e9 for _, w in windows])
    assert len(windows) == 10
    assert np.diff(ends_s).mean() == pytest.approx(0.5, abs=0.02)
    assert set(np.round(np.diff(ends_s) / (CHUNK / FS)).astype(int)) <= {5, 6}


def test_buffers_of_85_and_170_ms_give_the_same_windows():
    """naoqi_driver forwards ALAudioDevice's buffers whole: 4096 samples per channel by the
    spec, 8192 (170 ms) by NAOqi's documentation; the windows are counted in samples."""
    audio = np.arange(60 * CHUNK, dtype=np.float32)[None].repeat(4, axis=0)

    def windows(buffer_samples):
        scheduler = WindowScheduler(window_samples=6 * CHUNK, period_s=0.5)
        out = []
        for start in range(0, audio.shape[1], buffer_samples):
            chunk = AudioChunk(audio[:, start:start + buffer_samples], FS,
                               START_NS + round(start * 1e9 / FS))
            out += [w for w in [scheduler.add(chunk)] if w is not None]
        return out

    short, long = windows(CHUNK), windows(2 * CHUNK)
    assert all(w.samples.shape == (4, 6 * CHUNK) for w in short + long)
    # the 170 ms buffers end on every other 85 ms boundary: the windows are the same audio,
    # each ending at most one short buffer later
    assert len(long) == len(short) == 10
    for a, b in zip(short, long):
        assert 0 <= b.end_ns - a.end_ns <= CHUNK_NS + 1
        assert b.samples[0, -1] - a.samples[0, -1] in (0, CHUNK)
        assert abs((b.end_ns - b.start_ns) - 6 * CHUNK * 10**9 / FS) <= 2   # its samples' span
    # an odd size too: the window is trimmed to its length
    odd = windows(5000)
    assert odd and all(w.samples.shape == (4, 6 * CHUNK) for w in odd)


def test_a_window_counts_the_speech_of_its_own_buffers_only():
    scheduler = WindowScheduler(window_samples=3 * CHUNK, period_s=0.0)
    heard = [5, 0, 0, 1, 2, 0]
    windows = [scheduler.add(AudioChunk(np.zeros((4, CHUNK), np.float32), FS,
                                        START_NS + k * CHUNK * 10**9 // FS, speech))
               for k, speech in enumerate(heard)]
    assert [w.speech_chunks for w in windows if w is not None] == [5, 1, 3, 3]


def test_a_reset_starts_the_accumulation_over():
    scheduler = WindowScheduler(window_samples=3 * CHUNK, period_s=0.2)
    assert [scheduler.add(_chunk(k)) is not None for k in range(3)] == [False, False, True]
    scheduler.reset()
    produced = [scheduler.add(_chunk(k)) for k in range(10, 13)]
    assert [w is not None for w in produced] == [False, False, True]
    assert not produced[-1].continues_previous
    assert produced[-1].start_ns == _chunk(10).stamp_ns


def test_an_update_period_shorter_than_a_message_gives_a_window_per_message():
    scheduler = WindowScheduler(window_samples=2 * CHUNK, period_s=0.01)
    assert [scheduler.add(_chunk(k)) is not None for k in range(6)] == [False] + [True] * 5


def test_after_a_gap_only_the_chunks_after_it_are_kept_retimed():
    scheduler = WindowScheduler(window_samples=4 * CHUNK, period_s=0.2)
    for k in range(6):
        scheduler.add(_chunk(k, value=k))
    # chunks 4 and 5 came after 3 lost messages but were timed as if none were
    scheduler.restart_after_gap(retimed_chunks=2, shift_ns=3 * CHUNK_NS)
    windows = [scheduler.add(_chunk(k + 3, value=k)) for k in (6, 7)]
    assert windows[0] is None and windows[1] is not None
    assert windows[1].samples[0, ::CHUNK].tolist() == [4, 5, 6, 7]
    assert windows[1].start_ns == _chunk(7).stamp_ns and not windows[1].continues_previous
