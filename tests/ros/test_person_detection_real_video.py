"""person_detection as a process on real video: an excerpt of video_dev (one person leaving,
nobody, the next person entering), fitted into 640x480 with a constant depth plane, made into
a bag here and replayed lock-step through the node with its packaged configuration (NanoDet-m
at 384x512), and with the previous default, NanoDet-m at 416x416, in its place."""

import numpy as np
import pytest

from bag_factory import image_fields, write_rgbd_bag
from dec_bags import real_people
from test_replay import read_bag, replay
from person_detection import topics as person_topics

FIRST, LAST = 150, 300       # the end of the first person's walk, then the second's start
VIDEO_PERIOD_NS = 100_000_000   # the video's 10 fps
DEPTH_MM = 3000
CONFIGURATION = (real_people.WORKSPACE / 'person_detection' / 'config' /
                 'person_detection_configuration.yaml')


@pytest.fixture(scope='module', params=[None, 'person_detection_nanodet_m.onnx'],
                ids=['default', 'nanodet_416x416'])
def answers(request, tmp_path_factory):
    """{frame index: the node's answer}, with the packaged model or the one named."""
    if not real_people.VIDEO.is_file():
        pytest.skip(f'{real_people.VIDEO} is absent (shared development data)')
    depth = np.full((480, 640), DEPTH_MM, np.uint16)
    frames = [{'color': image_fields(np.ascontiguousarray(bgr[:, :, ::-1]), 'rgb8'),
               'depth': image_fields(depth, '16UC1')}
              for bgr in real_people.video_frames(FIRST, LAST - FIRST + 1)]
    assert len(frames) == LAST - FIRST + 1
    folder = tmp_path_factory.mktemp('video_dev')
    stamps = write_rgbd_bag(folder / 'excerpt', frames, period_ns=VIDEO_PERIOD_NS,
                            camera_info=[615.0, 0, 319.5, 0, 615.0, 239.5, 0, 0, 1])
    model = []
    if request.param:
        # the package configuration first, then the model on top
        override = folder / 'model.yaml'
        override.write_text(f'person_detection:\n  ros__parameters:\n'
                            f'    modelFile: {request.param}\n')
        model = ['--params-file', CONFIGURATION, '--params-file', override]
    result = replay('--bag', folder / 'excerpt', '--out', folder / 'out',
                    '--nodes', 'person_detection', *model, '--lockstep', timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    log = (folder / 'out.logs' / 'person_detection.log').read_text()
    assert f'ready: {request.param or "person_detection_nanodet_m_384x512.onnx"}' in log
    by_stamp = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m
                for m in read_bag(folder / 'out')[person_topics.DATA]}
    return {FIRST + index: by_stamp.get(stamp) for index, stamp in enumerate(stamps)}


def test_every_frame_is_answered(answers):
    assert all(msg is not None for msg in answers.values())


def test_people_well_in_view_are_found_with_one_id_each(answers):
    well = real_people.well_in_view(FIRST, LAST)
    assert {person for _index, person in well} == {0, 1}
    found = [index for index, _person in well if answers[index].person_label_id]
    # measured: 99 of 101 with either model, the misses the excerpt's first two frames, before
    # the tracker confirms the first person's track (trackConfirmationFrames 3). Over the
    # whole video: 100 % (384x512) and 99.3 % (416x416) (scripts/bench detectors)
    assert len(found) >= 0.95 * len(well), f'{len(found)} of {len(well)} frames'
    ids = {}
    for index, person in well:
        ids.setdefault(person, set()).update(answers[index].person_label_id)
    assert all(len(person_ids) == 1 for person_ids in ids.values()), ids
    assert ids[0] != ids[1]


def test_nobody_is_reported_while_the_room_is_empty(answers):
    (_, first_leaves), (second_enters, _) = real_people.PEOPLE_IN_VIEW[:2]
    empty = range(first_leaves + 1, second_enters)
    assert len(empty) > 20
    assert [i for i in empty if answers[i].person_label_id] == []
