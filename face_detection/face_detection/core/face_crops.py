"""Cut a face out of the image as a head-pose model wants it, and know how to map back."""

from dataclasses import dataclass
from typing import Optional, Tuple, Union

import cv2
import numpy as np


@dataclass(frozen=True)
class FaceCrop:
    pixels: np.ndarray
    # 2x3 affine map from crop pixels to image pixels
    to_image: np.ndarray

    @property
    def image_pixels_per_crop_pixel(self) -> float:
        return float(np.hypot(*self.to_image[:, 0]))


def eye_line_angle_deg(landmarks: Optional[np.ndarray]) -> float:
    """Clockwise on-screen tilt of the line from the image-left eye to the image-right eye."""
    if landmarks is None:
        return 0.0
    (left_x, left_y), (right_x, right_y) = landmarks[0], landmarks[1]
    return float(np.degrees(np.arctan2(right_y - left_y, right_x - left_x)))


def square_crop(bgr: np.ndarray, xyxy: np.ndarray, margin: float, size: int,
                rotation_deg: float = 0.0) -> FaceCrop:
    """A size x size crop centred on the box, `margin` times its longer side, turned by
    `rotation_deg` (clockwise on screen) so that a face tilted by that much comes out upright.

    Parts outside the image are black, so a face cut by the border keeps its proportions.
    """
    centre = ((xyxy[0] + xyxy[2]) / 2, (xyxy[1] + xyxy[3]) / 2)
    side = max(xyxy[2] - xyxy[0], xyxy[3] - xyxy[1], 1.0) * margin
    # OpenCV turns the content counter-clockwise by the angle, which undoes a clockwise tilt
    to_crop = cv2.getRotationMatrix2D(centre, rotation_deg, size / side)
    to_crop[:, 2] += (size / 2 - centre[0], size / 2 - centre[1])
    pixels = cv2.warpAffine(bgr, to_crop, (size, size), flags=cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return FaceCrop(pixels, cv2.invertAffineTransform(to_crop))


def expanded_box_crop(bgr: np.ndarray, xyxy: np.ndarray,
                      margin: Union[float, Tuple[float, float]], size: int) -> FaceCrop:
    """The box grown by `margin` (or by (width margin, height margin)) about its centre,
    clipped to the image, resized to size x size (aspect ratio not kept): the crop SixDRepNet
    was used with in the ROS 1 system, and WHENet's."""
    height, width = bgr.shape[:2]
    margin_x, margin_y = margin if isinstance(margin, tuple) else (margin, margin)
    centre_x, centre_y = (xyxy[0] + xyxy[2]) / 2, (xyxy[1] + xyxy[3]) / 2
    half_w, half_h = (xyxy[2] - xyxy[0]) * margin_x / 2, (xyxy[3] - xyxy[1]) * margin_y / 2
    x1 = int(np.clip(centre_x - half_w, 0, width - 1))
    y1 = int(np.clip(centre_y - half_h, 0, height - 1))
    # at least one pixel, for a box squashed flat against the border
    x2 = max(int(min(centre_x + half_w, width)), x1 + 1)
    y2 = max(int(min(centre_y + half_h, height)), y1 + 1)
    pixels = cv2.resize(bgr[y1:y2, x1:x2], (size, size), interpolation=cv2.INTER_LINEAR)
    to_image = np.array([[(x2 - x1) / size, 0.0, x1], [0.0, (y2 - y1) / size, y1]])
    return FaceCrop(pixels, to_image)
