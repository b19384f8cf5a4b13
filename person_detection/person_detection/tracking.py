"""BYTETrack over the detections of each frame (supervision's ByteTrack)."""

import warnings

import supervision as sv


class PersonTracker:
    """Gives each detection a persistent track id; detections without one are dropped.

    Updated on every processed frame, empty ones included, so tracks age and end.
    """

    def __init__(self, track_threshold: float, track_buffer: int, match_threshold: float,
                 frame_rate: int):
        with warnings.catch_warnings():
            # deprecated in favour of the trackers package; supervision is pinned below 0.31
            warnings.simplefilter('ignore', FutureWarning)
            self._tracker = sv.ByteTrack(track_activation_threshold=track_threshold,
                                         lost_track_buffer=track_buffer,
                                         minimum_matching_threshold=match_threshold,
                                         frame_rate=frame_rate)

    def update(self, detections: sv.Detections) -> sv.Detections:
        tracked = self._tracker.update_with_detections(detections)
        if tracked.tracker_id is None:
            return sv.Detections.empty()
        return tracked[tracked.tracker_id >= 0]
