"""Depth of another size than colour resampled onto the colour pixels
(dec_common.core.depth_registration): Pepper's stereo depth is 640x360 against its 320x240
colour (naoqi_driver's boot_config.json)."""

import numpy as np
import pytest

from dec_common.core.depth_registration import (SAME_PIXELS, SCALED, THROUGH_CAMERA_INFOS,
                                                DepthRegistration)
from dec_common.core.depth_sampling import Intrinsics, roi_depth

# Pepper's colour camera at QVGA, horizontal field of view about 57 degrees
COLOR = Intrinsics(fx=295.0, fy=295.0, cx=159.5, cy=119.5)
# a wider 640x360 depth camera (16:9), about 73 degrees
STEREO = Intrinsics(fx=430.0, fy=430.0, cx=319.5, cy=179.5)


def scene_depth(size, intrinsics, near_box):
    """Depth [h, w] of a wall at 3 m with a person at 1.5 m covering the colour pixels of
    `near_box` (seen through `intrinsics`): each pixel looks at its own ray."""
    width, height = size
    u = (np.arange(width) - intrinsics.cx) / intrinsics.fx
    v = (np.arange(height) - intrinsics.cy) / intrinsics.fy
    x1, y1, x2, y2 = near_box
    bx = ((x1 - COLOR.cx) / COLOR.fx, (x2 - COLOR.cx) / COLOR.fx)
    by = ((y1 - COLOR.cy) / COLOR.fy, (y2 - COLOR.cy) / COLOR.fy)
    near = ((v[:, None] >= by[0]) & (v[:, None] <= by[1]) &
            (u[None, :] >= bx[0]) & (u[None, :] <= bx[1]))
    return np.where(near, 1.5, 3.0).astype(np.float32)


def test_stereo_depth_through_both_camera_infos_puts_the_person_where_colour_sees_them():
    box = (200, 60, 260, 200)       # right of centre in the colour image
    depth = scene_depth((640, 360), STEREO, box)
    registration = DepthRegistration()
    registered = registration.onto_color(depth, (320, 240), COLOR, STEREO)
    assert registration.method == THROUGH_CAMERA_INFOS
    assert registered.shape == (240, 320) and registered.dtype == np.float32
    assert roi_depth(registered, box, (320, 240)) == pytest.approx(1.5)
    assert roi_depth(registered, (40, 60, 100, 200), (320, 240)) == pytest.approx(3.0)
    # the person's depth edges are within a pixel of the colour box
    columns = np.flatnonzero(registered[130] < 2.0)
    assert abs(columns[0] - box[0]) <= 1 and abs(columns[-1] - box[2]) <= 1


def test_without_the_depth_intrinsics_the_image_is_scaled_and_stays_approximate():
    box = (200, 60, 260, 200)
    depth = scene_depth((640, 360), STEREO, box)
    registration = DepthRegistration()
    scaled = registration.onto_color(depth, (320, 240), COLOR, None)
    assert registration.method == SCALED and scaled.shape == (240, 320)
    # scaled, the wider depth view shifts the person towards the centre: the box's centre
    # still falls on them here, its edges do not
    assert roi_depth(scaled, box, (320, 240)) == pytest.approx(1.5)
    columns = np.flatnonzero(scaled[130] < 2.0)
    assert columns[0] < box[0] - 5


def test_colour_pixels_the_depth_camera_does_not_see_get_no_reading():
    narrow = Intrinsics(fx=600.0, fy=600.0, cx=159.5, cy=89.5)    # 320x180, a narrow view
    depth = np.full((180, 320), 2.0, np.float32)
    registered = DepthRegistration().onto_color(depth, (320, 240), COLOR, narrow)
    assert registered[120, 160] == 2.0
    assert registered[0, 0] == 0.0 and registered[239, 319] == 0.0


def test_depth_with_the_colour_pixels_is_passed_through():
    depth = np.random.default_rng(0).random((480, 640)).astype(np.float32)
    registration = DepthRegistration()
    assert registration.onto_color(depth, (640, 480), None, None) is depth
    assert registration.method == SAME_PIXELS
