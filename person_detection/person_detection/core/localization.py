"""Where each tracked detection is: pixel centroid, depth and metric 3-D position."""

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np
import supervision as sv

from dec_common.core.depth_sampling import NAN3, Intrinsics, roi_depth


@dataclass(frozen=True)
class LocatedObject:
    track_id: str
    class_id: int
    class_name: str
    confidence: float
    centroid: Tuple[float, float, float]   # u, v pixels; z metres (0 = unknown)
    width: float
    height: float
    position: Tuple[float, float, float]   # colour optical frame, metres (NaN = unknown)


def locate(tracked: sv.Detections, class_names: Sequence[str], depth_m: np.ndarray,
           color_size: Tuple[int, int], intrinsics: Optional[Intrinsics]) -> List[LocatedObject]:
    """One LocatedObject per tracked detection, in the detections' order."""
    located = []
    for box, confidence, class_id, track_id in zip(tracked.xyxy, tracked.confidence,
                                                   tracked.class_id, tracked.tracker_id):
        x1, y1, x2, y2 = (float(v) for v in box)
        u, v = (x1 + x2) / 2, (y1 + y2) / 2
        z = roi_depth(depth_m, box, color_size)
        position = intrinsics.back_project(u, v, z) if intrinsics is not None else NAN3
        located.append(LocatedObject(str(int(track_id)), int(class_id),
                                     class_names[int(class_id)], float(confidence),
                                     (u, v, z), x2 - x1, y2 - y1, position))
    return located
