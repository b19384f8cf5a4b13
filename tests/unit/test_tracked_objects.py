"""The one reader of PersonDetection (dec_common.core.tracked_objects), on plain objects with
the message's fields as rosbags and tests give them: the class filter, the boxes, and the
arrays refused whole when their lengths disagree."""

from types import SimpleNamespace

import numpy as np
import pytest

from dec_common.core.tracked_objects import tracked_objects

NAN = float('nan')


def _point(x, y, z):
    return SimpleNamespace(x=x, y=y, z=z)


def _message(*tracks):
    """tracks: (id, class, centre (u, v, depth), size (w, h), position)."""
    return SimpleNamespace(
        header=SimpleNamespace(stamp=SimpleNamespace(sec=4, nanosec=7), frame_id='cam'),
        person_label_id=[t[0] for t in tracks], class_names=[t[1] for t in tracks],
        class_ids=[0 for _ in tracks], confidences=[0.5 + 0.1 * k for k in range(len(tracks))],
        centroids=[_point(*t[2]) for t in tracks], width=[t[3][0] for t in tracks],
        height=[t[3][1] for t in tracks], positions=[_point(*t[4]) for t in tracks])


SCENE = _message(('1', 'person', (100.0, 200.0, 2.0), (40.0, 120.0), (0.1, 0.2, 2.0)),
                 ('2', 'chair', (300.0, 400.0, 0.0), (60.0, 60.0), (NAN, NAN, NAN)),
                 ('3', 'person', (500.0, 220.0, 3.0), (50.0, 140.0), (NAN, NAN, NAN)))


def test_people_only_by_default_in_their_order():
    people = tracked_objects(SCENE)
    assert people.ids == ('1', '3') and people.class_names == ('person', 'person')
    assert people.stamp_ns == 4_000_000_007 and people.frame_id == 'cam'
    np.testing.assert_allclose(people.xyxy, [[80, 140, 120, 260], [475, 150, 525, 290]])
    np.testing.assert_allclose(people.depths_m, [2.0, 3.0])
    np.testing.assert_allclose(people.confidences, [0.5, 0.7])
    assert np.isnan(people.positions[1]).all()


def test_every_class_or_the_ones_asked_for():
    assert tracked_objects(SCENE, classes=None).ids == ('1', '2', '3')
    assert tracked_objects(SCENE, classes=('chair',)).ids == ('2',)
    empty = tracked_objects(_message())
    assert len(empty) == 0 and empty.xyxy.shape == (0, 4) and empty.positions.shape == (0, 3)


@pytest.mark.parametrize('field', ['class_names', 'class_ids', 'confidences', 'centroids',
                                   'width', 'height', 'positions'])
def test_a_message_whose_arrays_disagree_is_refused_naming_the_lengths(field):
    message = _message(('1', 'person', (100.0, 200.0, 2.0), (40.0, 120.0), (0.1, 0.2, 2.0)))
    setattr(message, field, [])
    with pytest.raises(ValueError, match=f'person_label_id 1, .*{field} 0'):
        tracked_objects(message)
