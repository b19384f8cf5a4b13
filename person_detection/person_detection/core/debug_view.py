"""The verbose-mode debug images: annotated colour and colourised depth."""

from typing import Sequence

import cv2
import numpy as np

from person_detection.core.localization import LocatedObject

DEPTH_RANGE_M = 5.0


def _colour(track_id: str):
    # a stable colour per track, so an id switch is visible at a glance
    hue = (int(track_id) * 47) % 180 if track_id.isdigit() else 0
    bgr = cv2.cvtColor(np.uint8([[[hue, 200, 255]]]), cv2.COLOR_HSV2BGR)[0, 0]
    return tuple(int(c) for c in bgr)


def annotate(bgr: np.ndarray, objects: Sequence[LocatedObject]) -> np.ndarray:
    image = bgr.copy()
    for obj in objects:
        u, v, z = obj.centroid
        x1, y1 = int(u - obj.width / 2), int(v - obj.height / 2)
        x2, y2 = int(u + obj.width / 2), int(v + obj.height / 2)
        colour = _colour(obj.track_id)
        cv2.rectangle(image, (x1, y1), (x2, y2), colour, 2)
        depth = f' {z:.2f} m' if z > 0 else ''
        label = f'#{obj.track_id} {obj.class_name} {obj.confidence:.2f}{depth}'
        cv2.putText(image, label, (x1 + 2, max(y1 - 6, 12)), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                    colour, 1, cv2.LINE_AA)
        cv2.circle(image, (int(u), int(v)), 3, colour, -1)
    return image


def colourise_depth(depth_m: np.ndarray) -> np.ndarray:
    """Near = warm, far = cool, no reading = black."""
    scaled = np.clip(depth_m / DEPTH_RANGE_M * 255.0, 0, 255).astype(np.uint8)
    image = cv2.applyColorMap(255 - scaled, cv2.COLORMAP_JET)
    image[depth_m <= 0] = 0
    return image
