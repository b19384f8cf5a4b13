"""Depth of a detection and its metric 3-D position, from an aligned (or scaled) depth image.

The depth of a box is the mean of the valid readings (finite, > 0) in a region of interest
around its centre, 10 % of the box's width and height (spec D4.2.1); it is 0.0 when the
region holds no valid reading. Positions are back-projected with the colour camera's
intrinsics and are NaN when the depth is unknown.
"""

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

ROI_FRACTION = 0.1
NAN3 = (math.nan, math.nan, math.nan)


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of the colour camera (from CameraInfo.k)."""

    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_k(cls, k: Sequence[float]) -> Optional['Intrinsics']:
        """None for an all-zero (uncalibrated) K."""
        fx, fy = float(k[0]), float(k[4])
        if fx <= 0 or fy <= 0:
            return None
        return cls(fx, fy, float(k[2]), float(k[5]))

    def back_project(self, u: float, v: float, z: float) -> Tuple[float, float, float]:
        """The optical-frame point (x right, y down, z forward) seen at (u, v) at depth z m.

        (u, v) are continuous image coordinates in which pixel i spans [i, i + 1), as
        detector boxes are; K's principal point counts pixel centres from 0, hence the 0.5.
        """
        if not z > 0:
            return NAN3
        return ((u - 0.5 - self.cx) * z / self.fx, (v - 0.5 - self.cy) * z / self.fy, z)


def roi_depth(depth_m: np.ndarray, box_xyxy: Sequence[float], color_size: Tuple[int, int],
              roi_fraction: float = ROI_FRACTION) -> float:
    """Mean valid depth (m) in the ROI around the box centre; 0.0 when there is none.

    box_xyxy is in colour-image pixels; color_size is (width, height) of the colour image,
    so a depth image of another resolution (Pepper) is sampled at the matching place.
    """
    x1, y1, x2, y2 = map(float, box_xyxy)
    scale_x = depth_m.shape[1] / color_size[0]
    scale_y = depth_m.shape[0] / color_size[1]
    centre_x, centre_y = (x1 + x2) / 2 * scale_x, (y1 + y2) / 2 * scale_y
    half_w = max((x2 - x1) * roi_fraction * scale_x / 2, 0.5)
    half_h = max((y2 - y1) * roi_fraction * scale_y / 2, 0.5)
    left = max(int(math.floor(centre_x - half_w)), 0)
    top = max(int(math.floor(centre_y - half_h)), 0)
    right = min(int(math.ceil(centre_x + half_w)), depth_m.shape[1])
    bottom = min(int(math.ceil(centre_y + half_h)), depth_m.shape[0])
    if right <= left or bottom <= top:
        return 0.0
    region = depth_m[top:bottom, left:right]
    valid = region[np.isfinite(region) & (region > 0)]
    return float(valid.mean()) if valid.size else 0.0
