"""Synthetic RGB-D sequences with exact ground truth, as a RealSense D435i with align_depth.

People are rectangular portrait sprites cut from photos shipped by scikit-image and
matplotlib, pasted on a textured wall. Every sprite pixel carries its actor's constant depth,
so the mean depth of any box inside a visible sprite is exactly that depth.

Boxes are [x1, y1, x2, y2] integer pixel bounds, half-open (`image[y1:y2, x1:x2]`); pixel
centres are at integer coordinates, as the intrinsics assume (cx = 319.5 for 640 columns).
"""

import functools
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import cv2
import numpy as np

WALL_DEPTH_M = 3.5
# A standing person's head top above the camera (camera 1.2 m, head top 1.7 m above the floor).
HEAD_TOP_ABOVE_CAMERA_M = 0.5


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of the colour camera (the aligned depth shares them)."""

    fx: float = 615.0
    fy: float = 615.0
    cx: float = 319.5
    cy: float = 239.5
    width: int = 640
    height: int = 480

    @property
    def K(self) -> List[List[float]]:
        return [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]]

    @property
    def P(self) -> List[List[float]]:
        return [[self.fx, 0.0, self.cx, 0.0], [0.0, self.fy, self.cy, 0.0], [0.0, 0.0, 1.0, 0.0]]

    def project(self, point: Sequence[float]) -> Tuple[float, float]:
        """Pixel (u, v) of a point [X, Y, Z] in the optical frame (X right, Y down, Z forward)."""
        x, y, z = point
        return self.fx * x / z + self.cx, self.fy * y / z + self.cy

    def back_project(self, u: float, v: float, z: float) -> List[float]:
        """The point [X, Y, Z] at depth z seen at pixel (u, v)."""
        return [(u - self.cx) * z / self.fx, (v - self.cy) * z / self.fy, z]


@dataclass(frozen=True)
class Photo:
    load: Callable[[], np.ndarray]  # RGB uint8
    crop: Tuple[int, int, int, int]  # rows y0:y1, columns x0:x1 of the portrait
    height_m: float  # physical height of the crop, estimated from the head's size in it
    faces_camera: bool = False  # a frontal face: mutual gaze with the robot


def _grace_hopper() -> np.ndarray:
    from matplotlib import cbook

    path = cbook.get_sample_data('grace_hopper.jpg', asfileobj=False)
    return cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)


def _astronaut() -> np.ndarray:
    from skimage import data

    return data.astronaut()


def _camera_man() -> np.ndarray:
    from skimage import data

    return np.repeat(data.camera()[:, :, None], 3, axis=2)


PHOTOS: Dict[str, Photo] = {
    'astronaut': Photo(_astronaut, (0, 512, 15, 375), 0.68, faces_camera=True),
    'grace_hopper': Photo(_grace_hopper, (0, 600, 0, 512), 0.62, faces_camera=True),
    'camera': Photo(_camera_man, (40, 512, 0, 350), 0.80),  # profile, facing right
}


@functools.lru_cache(maxsize=None)
def _portrait(photo: str) -> np.ndarray:
    y0, y1, x0, x1 = PHOTOS[photo].crop
    return np.ascontiguousarray(PHOTOS[photo].load()[y0:y1, x0:x1])


@functools.lru_cache(maxsize=256)
def _sprite(photo: str, height_px: int) -> np.ndarray:
    portrait = _portrait(photo)
    width_px = max(1, round(height_px * portrait.shape[1] / portrait.shape[0]))
    return cv2.resize(portrait, (width_px, height_px), interpolation=cv2.INTER_AREA)


@dataclass
class Actor:
    id: str
    photo: str
    track: List[Tuple[float, float]]  # per frame: (pixel column of the centre, depth in m)


@dataclass
class RgbdScenario:
    actors: List[Actor]
    fps: float = 15.0
    intrinsics: Intrinsics = field(default_factory=Intrinsics)
    wall_depth_m: float = WALL_DEPTH_M

    @property
    def n_frames(self) -> int:
        return len(self.actors[0].track)


@dataclass
class Frame:
    index: int
    rgb: np.ndarray  # H x W x 3 uint8
    depth: np.ndarray  # H x W uint16, millimetres
    people: List[dict]  # ground truth of the actors inside the image, nearest last


def wall_texture(intrinsics: Intrinsics, seed: int) -> np.ndarray:
    """A beige wall with blotches and grain, so the background is not trivially flat."""
    rng = np.random.default_rng(seed)
    size = (intrinsics.width, intrinsics.height)
    blotches = cv2.resize(rng.uniform(-1, 1, (12, 16)).astype(np.float32), size,
                          interpolation=cv2.INTER_CUBIC)[:, :, None]
    grain = rng.normal(0, 6, (intrinsics.height, intrinsics.width, 1))
    wall = np.array([200.0, 190.0, 170.0]) * (1 + 0.15 * blotches) + grain
    return np.clip(np.rint(wall), 0, 255).astype(np.uint8)


def _placement(actor: Actor, k: int, intr: Intrinsics) -> Tuple[np.ndarray, int, int, float]:
    """The actor's sprite at frame k, its unclipped top-left pixel and its depth in m."""
    u, z = actor.track[k]
    depth_m = round(z * 1000) / 1000  # what a 16UC1 mm image can hold exactly
    sprite = _sprite(actor.photo, round(intr.fy * PHOTOS[actor.photo].height_m / depth_m))
    x1 = round(u - (sprite.shape[1] - 1) / 2)
    y1 = round(intr.cy - intr.fy * HEAD_TOP_ABOVE_CAMERA_M / depth_m)
    return sprite, x1, y1, depth_m


def _bounding_box(mask: np.ndarray) -> Optional[List[int]]:
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return None
    return [int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1]


def render_frame(scenario: RgbdScenario, k: int, wall: np.ndarray) -> Frame:
    intr = scenario.intrinsics
    rgb = wall.copy()
    depth = np.full((intr.height, intr.width), round(scenario.wall_depth_m * 1000), np.uint16)
    owner = np.full(depth.shape, -1, np.int16)
    drawn = []
    placements = [(_placement(a, k, intr), i) for i, a in enumerate(scenario.actors)]
    # Far to near, so nearer people overwrite (occlude) farther ones in colour and depth.
    for (sprite, x1, y1, depth_m), i in sorted(placements, key=lambda p: -p[0][3]):
        h, w = sprite.shape[:2]
        bx1, by1 = max(x1, 0), max(y1, 0)
        bx2, by2 = min(x1 + w, intr.width), min(y1 + h, intr.height)
        if bx1 >= bx2 or by1 >= by2:
            continue
        rgb[by1:by2, bx1:bx2] = sprite[by1 - y1:by2 - y1, bx1 - x1:bx2 - x1]
        depth[by1:by2, bx1:bx2] = round(depth_m * 1000)
        owner[by1:by2, bx1:bx2] = i
        drawn.append((i, [bx1, by1, bx2, by2], depth_m))
    people = []
    for i, box, depth_m in drawn:
        x1, y1, x2, y2 = box
        mine = owner[y1:y2, x1:x2] == i
        visible_box = _bounding_box(mine)
        if visible_box is not None:
            visible_box = [visible_box[0] + x1, visible_box[1] + y1,
                           visible_box[2] + x1, visible_box[3] + y1]
        actor = scenario.actors[i]
        people.append({
            'id': actor.id,
            'photo': actor.photo,
            'box': box,
            'visible_box': visible_box,
            'depth_m': depth_m,
            'position': intr.back_project((x1 + x2 - 1) / 2, (y1 + y2 - 1) / 2, depth_m),
            'occluded_fraction': round(1.0 - float(mine.mean()), 4),
        })
    return Frame(k, rgb, depth, people)


def render(scenario: RgbdScenario, seed: int = 0) -> Iterator[Frame]:
    wall = wall_texture(scenario.intrinsics, seed)
    for k in range(scenario.n_frames):
        yield render_frame(scenario, k, wall)


def _linear(start: float, end: float, n: int) -> List[float]:
    return [float(x) for x in np.linspace(start, end, n)]


def people_walk(n_frames: int = 45) -> RgbdScenario:
    """Two people cross in opposite directions (the far one is mostly hidden for a few
    frames around the middle) while a third stands facing the camera."""
    near = _linear(380, -40, n_frames)
    far = _linear(-40, 400, n_frames)
    return RgbdScenario([
        Actor('walker_near', 'grace_hopper', [(u, 1.8) for u in near]),
        Actor('walker_far', 'camera', [(u, 2.6) for u in far]),
        Actor('standing', 'astronaut', [(540.0, 2.2)] * n_frames),
    ])


def still_people(n_frames: int = 5) -> RgbdScenario:
    """The three photos side by side, unoccluded, at known depths."""
    return RgbdScenario([
        Actor('camera', 'camera', [(130.0, 1.6)] * n_frames),
        Actor('astronaut', 'astronaut', [(340.0, 2.0)] * n_frames),
        Actor('grace_hopper', 'grace_hopper', [(530.0, 2.4)] * n_frames),
    ])
