"""A box in pixels as REP-155's normalised region of interest."""

from dataclasses import dataclass


@dataclass(frozen=True)
class NormalizedRoi:
    """hri_msgs/NormalizedRegionOfInterest2D without its header: corners in [0, 1] of the
    image width and height (top-left, bottom-right), and a confidence in [0, 1]."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float
    confidence: float


def _clip(value: float) -> float:
    return min(1.0, max(0.0, value))


def normalized_roi(centre_x: float, centre_y: float, width: float, height: float,
                   confidence: float, image_width: int, image_height: int) -> NormalizedRoi:
    """The box with this centre and size (pixels, origin top-left), divided by the image
    size; a box running over the image border is cut at the border, since REP-155 wants
    corners within [0, 1]."""
    if image_width <= 0 or image_height <= 0:
        raise ValueError(f'image size {image_width}x{image_height} must be positive')
    return NormalizedRoi(
        xmin=_clip((centre_x - width / 2) / image_width),
        ymin=_clip((centre_y - height / 2) / image_height),
        xmax=_clip((centre_x + width / 2) / image_width),
        ymax=_clip((centre_y + height / 2) / image_height),
        confidence=_clip(confidence))
