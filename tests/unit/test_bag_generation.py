"""The synthetic test bags: exact RGB-D ground truth, microphone geometry and timing, bag
layout, determinism. No ROS needed."""

import json
from collections import defaultdict
from pathlib import Path

import cv2
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from scipy.signal import correlate, correlation_lags

from dec_bags import audio_scene, generate, rgbd_scene
from dec_bags.typestore import typestore

MIC = {name: row for row, name in enumerate(audio_scene.MICROPHONES)}


@pytest.fixture(scope='module')
def walk():
    return list(rgbd_scene.render(rgbd_scene.people_walk()))


@pytest.fixture(scope='module')
def still():
    return list(rgbd_scene.render(rgbd_scene.still_people()))


@pytest.fixture(scope='module')
def clean_speech():
    return audio_scene.synthesize(audio_scene.AudioScenario(
        13.0, audio_scene.speech_azimuths().utterances, snr_db=None))


def _tiny_scenario():
    audio = audio_scene.AudioScenario(2.0, [audio_scene.Utterance('hello robot', 0.5, 0.0)])
    return generate.BagScenario('tiny', rgbd_scene.still_people(n_frames=3), audio)


def _read(bag):
    """{topic: [(log time, raw CDR, message)]} of a bag."""
    messages = defaultdict(list)
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        for connection, log_ns, raw in reader.messages():
            messages[connection.topic].append(
                (log_ns, bytes(raw), reader.deserialize(raw, connection.msgtype)))
    return messages


@pytest.fixture(scope='module')
def tiny_bags(tmp_path_factory):
    """The same scenario written twice, in two places."""
    return [generate.write_bag(_tiny_scenario(), tmp_path_factory.mktemp(f'run{k}'),
                               seed=7, compressed=True) for k in range(2)]


def test_depth_in_each_box_is_the_truth(walk, still):
    checked = 0
    for frame in walk + still:
        for person in frame.people:
            x1, y1, x2, y2 = person['box']
            roi = frame.depth[y1:y2, x1:x2].astype(int)
            mine = roi == round(person['depth_m'] * 1000)
            if person['occluded_fraction'] == 0:
                assert mine.all()
                checked += 1
            else:  # only nearer people hide it
                assert (roi[~mine] < person['depth_m'] * 1000).all()
            assert 1 - mine.mean() == pytest.approx(person['occluded_fraction'], abs=1e-4)
    assert checked > 100


def test_boxes_are_clipped_and_positions_back_project(walk):
    intr = rgbd_scene.Intrinsics()
    assert intr.K == [[615.0, 0.0, 319.5], [0.0, 615.0, 239.5], [0.0, 0.0, 1.0]]
    clipped = 0
    for frame in walk:
        for person in frame.people:
            x1, y1, x2, y2 = person['box']
            assert 0 <= x1 < x2 <= 640 and 0 <= y1 < y2 <= 480
            clipped += x1 == 0
            u, v = intr.project(person['position'])
            assert (u, v) == pytest.approx(((x1 + x2 - 1) / 2, (y1 + y2 - 1) / 2))
            assert person['position'][2] == person['depth_m']
            assert intr.back_project(u, v, person['depth_m']) == pytest.approx(person['position'])
    assert clipped > 10


def test_people_walk_crosses_with_brief_occlusion(walk):
    assert len(walk) == 45
    far = [next(p for p in f.people if p['id'] == 'walker_far') for f in walk]
    mostly_hidden = [f.index for f, p in zip(walk, far) if p['occluded_fraction'] > 0.5]
    assert 3 <= len(mostly_hidden) <= 12
    assert all(p['visible_box'] is not None for p in far)
    for frame in walk:
        near, standing = (next(p for p in frame.people if p['id'] == name)
                          for name in ('walker_near', 'standing'))
        assert near['occluded_fraction'] == standing['occluded_fraction'] == 0
        assert frame.people[-1]['id'] == 'walker_near'  # drawn last: nearest


def test_interleaving_round_trips_through_the_channel_map():
    rng = np.random.default_rng(1)
    audio = rng.uniform(-0.9, 0.9, (4, 3 * audio_scene.CHUNK_SAMPLES + 100)).astype(np.float32)
    chunks = audio_scene.naoqi_chunks(audio)
    assert len(chunks) == 4 and all(c.dtype == np.int16 and c.size == 4 * 4096 for c in chunks)
    frames = np.concatenate(chunks).reshape(-1, 4)
    for name, row in MIC.items():
        column = audio_scene.CHANNEL_MAP.index(audio_scene.NAOQI_CHANNEL[name])
        expected = np.rint(audio[row] * 32767).astype(np.int16)
        assert np.array_equal(frames[:audio.shape[1], column], expected)
    assert not frames[audio.shape[1]:].any()  # the last message is padded with zeros
    assert audio_scene.CHANNEL_MAP == [3, 5, 0, 2]
    assert list(audio_scene.MICROPHONES) == ['REAR_LEFT', 'REAR_RIGHT', 'FRONT_LEFT',
                                             'FRONT_RIGHT']


def _lag(audio, segment, late, early):
    """Samples by which microphone `late` hears the segment after microphone `early`."""
    i0, i1 = (round(segment[k] * audio_scene.FS) for k in ('start_s', 'end_s'))
    a, b = audio[MIC[late], i0:i1], audio[MIC[early], i0:i1]
    return correlation_lags(len(a), len(b))[np.argmax(correlate(a, b))]


def test_arrival_order_follows_the_azimuth(clean_speech):
    audio, truth = clean_speech
    by_azimuth = {s['azimuth_deg']: s for s in truth['segments']}
    assert set(by_azimuth) >= {0.0, 90.0, 180.0, -90.0}
    assert _lag(audio, by_azimuth[0.0], 'REAR_LEFT', 'FRONT_LEFT') > 5  # ~8 samples
    assert _lag(audio, by_azimuth[180.0], 'REAR_LEFT', 'FRONT_LEFT') < -5
    assert _lag(audio, by_azimuth[90.0], 'FRONT_RIGHT', 'FRONT_LEFT') > 5
    assert _lag(audio, by_azimuth[-90.0], 'FRONT_RIGHT', 'FRONT_LEFT') < -5


def test_segments_match_the_energy_envelope(clean_speech):
    audio, truth = clean_speech
    fs = audio_scene.FS
    envelope = np.sqrt(np.convolve(audio[MIC['FRONT_LEFT']] ** 2, np.ones(480) / 480, 'same'))
    loud = envelope > 0.03 * envelope.max()
    segments = truth['segments']
    for segment, following in zip(segments, segments[1:] + [None]):
        i0, i1 = round(segment['start_s'] * fs), round(segment['end_s'] * fs)
        window = np.flatnonzero(loud[i0 - fs // 2:i1 + fs // 2]) - fs // 2
        assert abs(window[0]) < 0.02 * fs and abs(window[-1] - (i1 - i0)) < 0.02 * fs
        if following:
            assert following['start_s'] - segment['end_s'] >= 1.0
    assert truth['segments'][0]['start_s'] == pytest.approx(1.0 + 1.5 / 343.0, abs=1e-4)


def test_noise_is_scaled_to_the_snr(clean_speech):
    clean, truth = clean_speech
    noisy, noisy_truth = audio_scene.synthesize(audio_scene.speech_azimuths())
    speech = np.zeros(clean.shape[1], bool)
    for s in truth['segments']:
        speech[round(s['start_s'] * 48000):round(s['end_s'] * 48000)] = True
    noise = noisy - clean
    snr = 10 * np.log10(np.mean(clean[:, speech] ** 2) / np.mean(noise ** 2))
    assert snr == pytest.approx(10.0, abs=0.1)
    expected = 'pepper_fan' if audio_scene.FAN_NOISE_PATH.is_file() else 'synthetic_fan'
    assert noisy_truth['noise'] == expected


def test_synthetic_fan_noise_stands_in_for_a_missing_recording(tmp_path):
    audio, truth = audio_scene.synthesize(audio_scene.noise_only(1.0),
                                          fan_noise_path=tmp_path / 'absent.npy')
    assert truth['noise'] == 'synthetic_fan'
    assert 10 * np.log10(np.mean(audio.astype(float) ** 2)) == pytest.approx(-40.0, abs=0.1)


def test_reverberation_leaves_a_tail():
    tails = []
    for rt60_s in (None, 0.4):
        audio, truth = audio_scene.synthesize(audio_scene.AudioScenario(
            1.5, [audio_scene.Utterance('hello robot', 0.2, 0.0)], snr_db=None, rt60_s=rt60_s))
        end = round(truth['segments'][0]['end_s'] * 48000)
        tails.append(np.mean(audio[:, end + 2400:end + 14400] ** 2) / np.mean(audio ** 2))
        assert (truth['room']['max_order'] > 0) == (rt60_s is not None)
    assert tails[1] > 100 * tails[0]


def test_bag_topics_counts_and_encodings(tiny_bags):
    bag = _read(tiny_bags[0])
    truth = json.loads((tiny_bags[0].parent / 'tiny.truth.json').read_text())
    assert set(bag) == set(truth['topics']) == {
        generate.COLOR, generate.DEPTH, generate.COLOR_INFO, generate.DEPTH_INFO,
        generate.COLOR_JPEG, generate.DEPTH_PNG, generate.AUDIO}
    n_audio = -(-2 * 48000 // 4096)
    assert {t: len(m) for t, m in bag.items()} == dict(
        {t: 3 for t in truth['topics'] if t != generate.AUDIO}, **{generate.AUDIO: n_audio})
    assert truth['audio']['n_messages'] == n_audio
    for k, frame in enumerate(truth['video']['frames']):
        topics = [generate.COLOR_INFO, generate.DEPTH_INFO, generate.DEPTH, generate.DEPTH_PNG,
                  generate.COLOR, generate.COLOR_JPEG]
        log_times = [bag[t][k][0] for t in topics]
        assert log_times == sorted(log_times) and log_times[-1] - log_times[0] < 10_000
        for t in topics:
            header = bag[t][k][2].header
            assert header.frame_id == 'camera_color_optical_frame'
            assert header.stamp.sec * 10**9 + header.stamp.nanosec == frame['stamp_ns']
        info = bag[generate.COLOR_INFO][k][2]
        assert info.distortion_model == 'plumb_bob' and list(info.k) == [615, 0, 319.5, 0, 615,
                                                                         239.5, 0, 0, 1]
        color, depth = bag[generate.COLOR][k][2], bag[generate.DEPTH][k][2]
        assert (color.encoding, color.step, depth.encoding, depth.step) == ('rgb8', 1920,
                                                                            '16UC1', 1280)
        raw_depth = depth.data.view(np.uint16).reshape(480, 640)
        png = bag[generate.DEPTH_PNG][k][2]
        assert png.format == '16UC1; compressedDepth png'
        assert bytes(png.data[:12]) == bytes(12)
        assert np.array_equal(cv2.imdecode(png.data[12:], cv2.IMREAD_UNCHANGED), raw_depth)
        jpeg = bag[generate.COLOR_JPEG][k][2]
        assert jpeg.format == 'rgb8; jpeg compressed bgr8'
        decoded = cv2.cvtColor(cv2.imdecode(jpeg.data, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        assert np.abs(decoded.astype(int) - color.data.reshape(480, 640, 3)).mean() < 4
        for person in frame['people']:
            x1, y1, x2, y2 = person['box']
            assert (raw_depth[y1:y2, x1:x2] == round(person['depth_m'] * 1000)).all()
    for k, (_, _, message) in enumerate(bag[generate.AUDIO]):
        assert message.frequency == 48000 and list(message.channel_map) == [3, 5, 0, 2]
        assert message.data.size == 4 * 4096
        stamp = message.header.stamp.sec * 10**9 + message.header.stamp.nanosec
        # as naoqi_driver stamps: on arrival, once the last sample is in
        assert stamp == generate.START_NS + round((k + 1) * 4096 * 10**9 / 48000)


def test_generation_is_deterministic(tiny_bags):
    first, second = (_read(bag) for bag in tiny_bags)
    assert first.keys() == second.keys()
    for topic in first:
        assert [m[:2] for m in first[topic]] == [m[:2] for m in second[topic]]
    truths = [(bag.parent / 'tiny.truth.json').read_text() for bag in tiny_bags]
    assert truths[0] == truths[1]


def test_cli_lists_and_overwrites(tmp_path, capsys):
    assert generate.main(['--list']) == 0
    assert set(generate.SCENARIOS) <= set(capsys.readouterr().out.split())
    for _ in range(2):
        assert generate.main(['--out', str(tmp_path), '--scenario', 'still_people']) == 0
    truth = json.loads((tmp_path / 'still_people.truth.json').read_text())
    assert len(truth['video']['frames']) == 5 and truth['audio'] is None
    assert len(_read(tmp_path / 'still_people')[generate.COLOR]) == 5
