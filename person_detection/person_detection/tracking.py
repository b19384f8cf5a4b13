"""BYTETrack over the detections of each frame (supervision's ByteTrack).

BYTETrack as designed: detections from the confidence threshold up reach it. Those at or above
`track_threshold` are matched to tracks first (and start new ones from track_threshold + 0.1,
its rule); the weaker ones are then matched to the tracks still unmatched (IoU > 0.5), which
keeps a track through a frame where the person is blurred or half hidden.
"""

import warnings

import supervision as sv


class PersonTracker:
    """Gives each detection a persistent track id; detections without one are dropped.

    Updated on every processed frame, empty ones included, so tracks age and end.
    `match_iou` is the smallest overlap for the first association: supervision takes it as a
    cost, 1 - IoU x score, so it gets 1 - match_iou.
    """

    def __init__(self, track_threshold: float, track_buffer: int, match_iou: float,
                 frame_rate: int):
        with warnings.catch_warnings():
            # deprecated in favour of the trackers package; supervision is pinned below 0.31
            warnings.simplefilter('ignore', FutureWarning)
            self._tracker = sv.ByteTrack(track_activation_threshold=track_threshold,
                                         lost_track_buffer=track_buffer,
                                         minimum_matching_threshold=1.0 - match_iou,
                                         frame_rate=frame_rate)

    def update(self, detections: sv.Detections) -> sv.Detections:
        tracked = self._tracker.update_with_detections(detections)
        if tracked.tracker_id is None:
            return sv.Detections.empty()
        return tracked[tracked.tracker_id >= 0]
