"""PersonTracker.predict: the camera frames the detector skips (detectionInterval above 1)."""

import numpy as np
import supervision as sv

from person_detection.core.tracking import PersonTracker

FRAME_SIZE = (640, 480)


def _detections(boxes, confidence):
    return sv.Detections(xyxy=np.array(boxes, np.float32).reshape(-1, 4),
                         confidence=np.full(len(boxes), confidence, np.float32),
                         class_id=np.zeros(len(boxes), int))


def _tracker(track_buffer=30, frame_rate=15, confirmation_frames=1):
    return PersonTracker(0.4, track_buffer=track_buffer, match_iou=0.2, frame_rate=frame_rate,
                         confirmation_frames=confirmation_frames)


def _box(frame, step=6):
    """A person walking right, `step` px a camera frame."""
    return [100 + step * frame, 50, 180 + step * frame, 300]


def test_between_detections_a_walker_is_given_on_his_predicted_course():
    tracker = _tracker()
    confidences = {}
    for frame in range(0, 20, 2):         # detected on the even frames
        confidences[frame] = 0.5 + frame / 100
        detected = tracker.update(_detections([_box(frame)], confidences[frame]))
        predicted = tracker.predict(FRAME_SIZE)
        assert list(detected.tracker_id) == [1] and list(predicted.tracker_id) == [1]
        # the confidence of the match it is predicted from
        assert predicted.confidence[0] == np.float32(confidences[frame])
    # once the filter has the walker's speed, the skipped frame's box is where he is
    np.testing.assert_allclose(predicted.xyxy[0], _box(19), atol=2.0)


def test_a_track_the_last_detection_did_not_match_is_not_predicted():
    """A lost or tentative track has no box to give: only the tracks matched in the last
    detected frame are."""
    tracker = _tracker(confirmation_frames=3)
    tracker.update(sv.Detections.empty())          # the stream has begun: no first-frame rule
    tracker.update(_detections([_box(0)], 0.9))
    assert len(tracker.predict(FRAME_SIZE)) == 0   # tentative
    for frame in (2, 4):
        tracker.update(_detections([_box(frame)], 0.9))
    assert list(tracker.predict(FRAME_SIZE).tracker_id) == [1]   # confirmed at frame 4
    tracker.update(sv.Detections.empty())          # hidden
    assert len(tracker.predict(FRAME_SIZE)) == 0   # lost


def test_predicted_boxes_are_clipped_to_the_frame_and_those_outside_are_not_given():
    tracker = _tracker()
    for frame in range(0, 8, 2):                   # leaving at the right edge, 30 px a frame
        tracker.update(_detections([[560 + 30 * frame, 50, 640, 300]], 0.9))
        tracker.predict(FRAME_SIZE)
    edge = tracker.update(_detections([[630, 50, 640, 300]], 0.9))
    assert len(edge) == 1
    predicted = tracker.predict(FRAME_SIZE)
    assert len(predicted) == 0 or (predicted.xyxy[:, 2] <= 640).all()
    for frame in range(30):                        # the box moves out of view
        predicted = tracker.predict(FRAME_SIZE)
        assert ((predicted.xyxy >= 0) & (predicted.xyxy <= [640, 480, 640, 480])).all()
        assert (predicted.xyxy[:, 2] > predicted.xyxy[:, 0]).all()


def test_a_weak_detection_after_a_predicted_frame_still_keeps_the_track():
    """BYTETrack's second association takes the tracks matched in the last frame the
    detector ran on: a predicted frame between does not make the track count as lost."""
    tracker = _tracker()
    tracker.update(_detections([_box(0)], 0.9))
    tracker.predict(FRAME_SIZE)
    kept = tracker.update(_detections([_box(2)], 0.2))   # below trackThreshold 0.4
    assert list(kept.tracker_id) == [1]


def test_the_lost_track_buffer_counts_camera_frames_predicted_ones_included():
    """trackBuffer 4 at 30 fps: a track unmatched for more than 4 camera frames ends, however
    many of them the detector skipped."""
    tracker = _tracker(track_buffer=4, frame_rate=30)
    tracker.update(_detections([_box(0)], 0.9))
    for _ in range(2):                     # frames 2-5: hidden, two of them detected
        tracker.predict(FRAME_SIZE)
        tracker.update(sv.Detections.empty())
    tracker.predict(FRAME_SIZE)            # frame 6: 5 frames since the last match
    back = tracker.update(_detections([_box(6)], 0.9))
    assert len(back) == 1 and list(back.tracker_id) != [1]   # a new track, a new id


def test_within_the_buffer_a_hidden_track_is_found_again_with_its_id():
    tracker = _tracker(track_buffer=8, frame_rate=30)
    tracker.update(_detections([_box(0)], 0.9))
    tracker.predict(FRAME_SIZE)
    tracker.update(sv.Detections.empty())
    tracker.predict(FRAME_SIZE)
    back = tracker.update(_detections([_box(0)], 0.9))   # frame 5, where he was last
    assert list(back.tracker_id) == [1]
