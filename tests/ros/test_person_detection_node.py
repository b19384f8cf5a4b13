"""person_detection as a process: generated RGB-D bags replayed through it with scripts/replay.

Ground truth comes from the bag generator (scripts/dec_bags): people are photo sprites at
known depths, so the depth of every box is known exactly.
"""

import json
import math

import cv2
import numpy as np
import pytest

from bag_factory import image_fields, write_rgbd_bag
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.face_media import astronaut
from person_detection.person_detection_parameters import PARAMETERS
from test_replay import read_bag, replay
from person_detection import topics as person_topics

NODE = '--nodes', 'person_detection'
DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}
CONFIRMATION_FRAMES = DEFAULTS['trackConfirmationFrames']


def _people_walk_through_the_node(folder, detection_interval=None):
    """people_walk (two walkers crossing, one briefly hidden, one standing) through the node
    with its defaults, or another detectionInterval."""
    bag = write_bag(SCENARIOS['people_walk'](), folder)
    params = ()
    if detection_interval is not None:
        (folder / 'interval.yaml').write_text(
            'person_detection:\n  ros__parameters:\n'
            f'    detectionInterval: {detection_interval}\n')
        params = ('--params-file', folder / 'interval.yaml')
    result = replay('--bag', bag, '--out', folder / 'out', *NODE, '--lockstep', *params,
                    timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    truth = json.loads((folder / 'people_walk.truth.json').read_text())
    return read_bag(folder / 'out')[person_topics.DATA], truth


@pytest.fixture(scope='module')
def people_walk(tmp_path_factory):
    return _people_walk_through_the_node(tmp_path_factory.mktemp('people_walk'))


@pytest.fixture(scope='module')
def people_walk_every_frame(tmp_path_factory):
    return _people_walk_through_the_node(tmp_path_factory.mktemp('every_frame'), 1)


def _stamp(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def _match(msg, people):
    """{truth id: detection index}, each truth person to the nearest detected centroid."""
    matches = {}
    for person in people:
        x1, y1, x2, y2 = person['box']
        centre = ((x1 + x2) / 2, (y1 + y2) / 2)
        distances = [math.dist(centre, (c.x, c.y)) for c in msg.centroids]
        if distances and min(distances) < 0.25 * (x2 - x1):
            matches[person['id']] = int(np.argmin(distances))
    return matches


def test_every_frame_is_answered_with_its_own_header(people_walk):
    detections, truth = people_walk
    frames = truth['video']['frames']
    assert [_stamp(m) for m in detections] == [f['stamp_ns'] for f in frames]
    assert {m.header.frame_id for m in detections} == {'camera_color_optical_frame'}
    assert all(set(m.class_names) <= {'person'} for m in detections)


def _track_ids(detections, truth):
    """{truth id: the track ids published for him where he is mostly in view}"""
    ids = {}
    for msg, frame in zip(detections, truth['video']['frames']):
        visible = [p for p in frame['people'] if p['occluded_fraction'] < 0.3]
        for person_id, index in _match(msg, visible).items():
            ids.setdefault(person_id, set()).add(msg.person_label_id[index])
    return ids


def test_track_ids_persist_through_walking_and_occlusion(people_walk_every_frame):
    """With the detector on every frame (detectionInterval 1)."""
    ids = _track_ids(*people_walk_every_frame)
    assert set(ids) == {'walker_near', 'walker_far', 'standing'}
    # one id each for the whole sequence: the far walker's survives being hidden
    assert all(len(track_ids) == 1 for track_ids in ids.values()), ids
    assert len(set.union(*ids.values())) == 3


def test_track_ids_with_the_detector_on_every_other_frame(people_walk):
    """The default detectionInterval 2: the near walker and the standing person keep their
    ids. The far walker, hidden for 7 frames, comes back with a second: his last confident
    detection before he is hidden falls on a skipped frame, the filter's speed for him is
    too low, and its prediction misses him when he reappears (README, Numbers now)."""
    ids = _track_ids(*people_walk)
    assert set(ids) == {'walker_near', 'walker_far', 'standing'}
    assert len(ids['walker_near']) == len(ids['standing']) == 1
    assert len(ids['walker_far']) <= 2
    assert len(set.union(*ids.values())) == 2 + len(ids['walker_far'])


def _nearest(point, centroids):
    return min(math.dist((point.x, point.y), (c.x, c.y)) for c in centroids)


def test_frames_the_detector_skips_are_answered_near_where_it_would_find_the_people(
        people_walk, people_walk_every_frame):
    """The default detectionInterval (2) against 1, the same bag: on the frames the detector
    runs on, the same boxes; on the frames between, each person is given close to the box the
    detector gives there, much closer than his box of the frame before (the walkers move
    about 10 px a frame)."""
    interval = DEFAULTS['detectionInterval']
    assert interval == 2
    (skipping, truth), (every, _truth) = people_walk, people_walk_every_frame
    assert len(every) == len(skipping) == len(truth['video']['frames'])
    predicted, held = [], []
    for index, (skipped, detected) in enumerate(zip(skipping, every)):
        offsets = [_nearest(c, detected.centroids) for c in skipped.centroids]
        if index % interval == 0:
            assert all(offset < 0.01 for offset in offsets), (index, offsets)
            before = dict(zip(skipped.person_label_id, skipped.centroids))
            continue
        predicted.extend(offsets)
        held.extend(_nearest(before[label], detected.centroids)
                    for label in skipped.person_label_id if label in before)
    assert len(predicted) > 40     # 22 skipped frames, two or three people each
    assert np.median(predicted) < 3.5 and np.percentile(predicted, 90) < 13, predicted
    assert np.median(predicted) < np.median(held) / 2, (predicted, held)


def test_depth_and_positions_match_the_ground_truth(people_walk):
    """Localisation (ROI depth + back-projection) is within 2 cm of the truth at the detected
    pixel; against the true box centre the detector's own box offset adds a little more."""
    detections, truth = people_walk
    intrinsics = truth['video']['intrinsics']
    depth_errors, localisation_errors, position_errors = [], [], []
    for msg, frame in zip(detections, truth['video']['frames']):
        visible = [p for p in frame['people'] if p['occluded_fraction'] == 0.0]
        for person_id, index in _match(msg, visible).items():
            person = next(p for p in visible if p['id'] == person_id)
            centroid, position = msg.centroids[index], msg.positions[index]
            depth_errors.append(abs(centroid.z - person['depth_m']))
            # the true point on the ray through the detected centroid
            true_z = person['depth_m']
            on_ray = ((centroid.x - 0.5 - intrinsics['cx']) * true_z / intrinsics['fx'],
                      (centroid.y - 0.5 - intrinsics['cy']) * true_z / intrinsics['fy'], true_z)
            localisation_errors.append(math.dist((position.x, position.y, position.z), on_ray))
            position_errors.append(math.dist((position.x, position.y, position.z),
                                             person['position']))
    assert len(depth_errors) > 80
    assert max(depth_errors) < 0.02
    assert max(localisation_errors) < 0.02
    assert np.median(position_errors) < 0.03
    assert np.percentile(position_errors, 95) < 0.10   # boxes of people passing each other


def _bad_input_frames():
    good_color = astronaut()[16:496, :, :]                   # 480 x 512
    good_color = cv2.copyMakeBorder(good_color, 0, 0, 64, 64, cv2.BORDER_CONSTANT)
    rgb = np.ascontiguousarray(good_color[:, :, ::-1])
    depth = np.full((480, 640), 2000, np.uint16)
    good = {'color': image_fields(rgb, 'rgb8'), 'depth': image_fields(depth, '16UC1')}
    # every other pixel NaN: wherever the person's depth window falls, its valid pixels
    # (and so its depth) are 2.0 m, and a NaN averaged in would show as NaN or a wrong depth
    nan_depth = np.full((480, 640), 2.0, np.float32)
    nan_depth[(np.indices((480, 640)).sum(axis=0) % 2) == 1] = np.nan
    # good frames first, as many as the tracker needs to confirm the astronaut's track
    return [good] * CONFIRMATION_FRAMES + [
        {'color': dict(image_fields(rgb, 'rgb8'), encoding='yuv9'),
         'depth': image_fields(depth, '16UC1')},                       # unknown encoding
        {'color': image_fields(rgb, 'rgb8'),
         'depth': image_fields(np.full((480, 480), 2000, np.uint16), '16UC1')},   # size
        {'color': dict(image_fields(rgb, 'rgb8'), data=b'\x00' * 1000),          # truncated
         'depth': image_fields(depth, '16UC1')},
        {'color': {'encoding': 'rgb8', 'height': 0, 'width': 0, 'step': 0, 'data': b''},
         'depth': image_fields(depth, '16UC1')},                       # empty image
        {'color': image_fields(rgb, 'rgb8'), 'depth': image_fields(nan_depth, '32FC1')},
        good,
    ]


def test_bad_input_is_named_skipped_and_survived(tmp_path):
    stamps = write_rgbd_bag(tmp_path / 'bad', _bad_input_frames(),
                            camera_info=[615.0, 0, 319.5, 0, 615.0, 239.5, 0, 0, 1])
    # lock-step, so that no frame is dropped as stale behind a slow one on a loaded machine:
    # a broken frame gets no answer, and the player goes on after the timeout
    result = replay('--bag', tmp_path / 'bad', '--out', tmp_path / 'out', *NODE,
                    '--lockstep', '--lockstep-timeout', '3')
    assert result.returncode == 0, result.stdout + result.stderr    # the node exited cleanly
    answered = {_stamp(m): m for m in read_bag(tmp_path / 'out')[person_topics.DATA]}
    # the good frames, the depth of another size (scaled onto the colour pixels) and the
    # NaN-depth frame are answered; the broken ones are skipped
    first_broken, nan_depth = CONFIRMATION_FRAMES, CONFIRMATION_FRAMES + 4
    other_size = first_broken + 1
    assert sorted(answered) == stamps[:first_broken] + [stamps[other_size]] + stamps[nan_depth:]
    assert answered[stamps[other_size]].centroids[0].z == pytest.approx(2.0)
    assert len(answered[stamps[first_broken - 1]].centroids) == 1
    nan_frame = answered[stamps[nan_depth]]
    assert len(nan_frame.centroids) == 1
    assert nan_frame.centroids[0].z == pytest.approx(2.0)
    log = (tmp_path / 'out.logs' / 'person_detection.log').read_text()
    for problem in ("encoding 'yuv9' is not supported",
                    'depth 480x480 mapped onto colour 640x480: scaled (no depth camera_info)',
                    'truncated', 'empty rgb8 image'):
        assert problem in log, problem


def test_compressed_input_gives_the_raw_results(tmp_path):
    bag = write_bag(SCENARIOS['still_people'](), tmp_path, compressed=True)
    params = tmp_path / 'compressed.yaml'
    params.write_text('person_detection:\n  ros__parameters:\n    useCompressed: true\n')
    results = {}
    for name, extra in (('raw', ()), ('compressed', ('--params-file', params))):
        result = replay('--bag', bag, '--out', tmp_path / name, *NODE, '--lockstep', *extra)
        assert result.returncode == 0, result.stdout + result.stderr
        results[name] = read_bag(tmp_path / name)[person_topics.DATA]
    frames = json.loads((tmp_path / 'still_people.truth.json').read_text())['video']['frames']
    assert len(results['raw']) == len(results['compressed']) == len(frames)
    for index, (raw, compressed) in enumerate(zip(results['raw'], results['compressed'])):
        assert _stamp(raw) == _stamp(compressed)
        # published once the tracker has confirmed the people's tracks
        assert len(raw.centroids) >= 2 or index < CONFIRMATION_FRAMES - 1
        assert len(compressed.centroids) == len(raw.centroids)
        for a, b in zip(sorted(raw.centroids, key=lambda c: c.x),
                        sorted(compressed.centroids, key=lambda c: c.x)):
            assert math.dist((a.x, a.y), (b.x, b.y)) < 5      # JPEG shifts boxes by pixels
            assert b.z == pytest.approx(a.z, abs=0.02)         # PNG depth is lossless
