"""A depth image of another size than the colour image, resampled onto the colour pixels.

The RealSense's aligned depth is registered by its driver (same size, same pixels). Pepper's
depth camera is another camera: 320x240 like the colour camera on robots with an Xtion,
640x360 on robots with stereo depth (naoqi_driver's boot_config.json). Each colour pixel
takes the depth pixel on the same viewing ray through both cameras' intrinsics (pinhole to
pinhole, the cameras' few centimetres apart neglected), or, without the depth camera's
intrinsics, the pixel at the same relative place in the image (scaled). Either mapping is
separable (a column depends only on the column), so it is two index vectors, kept while the
sizes and intrinsics stay the same. Colour pixels the depth camera does not see get 0 (no
reading).
"""

from typing import Optional, Tuple

import numpy as np

from dec_common.core.depth_sampling import Intrinsics

SAME_PIXELS = 'same pixels'
THROUGH_CAMERA_INFOS = 'through both camera_infos'
SCALED = 'scaled (no depth camera_info)'


def _axis_map(n_color: int, n_depth: int, color_f: Optional[float], color_c: Optional[float],
              depth_f: Optional[float], depth_c: Optional[float]) -> np.ndarray:
    """For each colour pixel index on one axis, the depth pixel index (-1: outside)."""
    centres = np.arange(n_color) + 0.5
    if color_f is None:
        positions = centres * n_depth / n_color
    else:
        # the ray through the colour pixel centre, where the depth camera sees it
        positions = (centres - 0.5 - color_c) / color_f * depth_f + depth_c + 0.5
    index = np.floor(positions).astype(np.int64)
    index[(index < 0) | (index >= n_depth)] = -1
    return index


class DepthRegistration:
    """Resamples depth images onto the colour pixels; `method` says how the last one was."""

    def __init__(self):
        self._key = None
        self._maps: Tuple[np.ndarray, np.ndarray] = (np.empty(0), np.empty(0))
        self.method = SAME_PIXELS

    def onto_color(self, depth: np.ndarray, color_size: Tuple[int, int],
                   color_intrinsics: Optional[Intrinsics],
                   depth_intrinsics: Optional[Intrinsics]) -> np.ndarray:
        """`depth` [h, w] as seen at each pixel of a colour image of `color_size` (w, h)."""
        width, height = color_size
        if depth.shape[:2] == (height, width):
            self.method = SAME_PIXELS
            return depth
        both = color_intrinsics is not None and depth_intrinsics is not None
        key = (depth.shape[:2], color_size, color_intrinsics if both else None,
               depth_intrinsics if both else None)
        if key != self._key:
            c, d = (color_intrinsics, depth_intrinsics) if both else (None, None)
            self._maps = (
                _axis_map(height, depth.shape[0], c and c.fy, c and c.cy, d and d.fy, d and d.cy),
                _axis_map(width, depth.shape[1], c and c.fx, c and c.cx, d and d.fx, d and d.cx))
            self._key = key
        self.method = THROUGH_CAMERA_INFOS if both else SCALED
        rows, columns = self._maps
        registered = depth[np.clip(rows, 0, None)[:, None], np.clip(columns, 0, None)[None, :]]
        outside = (rows < 0)[:, None] | (columns < 0)[None, :]
        return np.where(outside, 0.0, registered).astype(depth.dtype, copy=False)
