"""Where to look for faces when the person boxes are known: the top of each person box, and
around the faces found on the frame before, so that the face detector reads a few small
crops instead of the whole frame (its cost grows with the pixels it reads).

A face is tied to a person only when its centre is in the top TOP_SHARE of the person's box
(face_association), so regions over that part, with a margin for the rest of the face, lose
no face that could be tied to a person. Around last frame's faces keeps a face whose person
was missed on this frame. (Searching a person whose face was found only around that face
read 16.2 % of the real video's pixels against 16.6 % and lost 9 of its 49 faces: CenterFace
scores a face lower without the body around it; docs/benchmarks.md.)

A region whose every person had a face on the frame before is read scaled down so that the
smallest of those faces is FACE_SIDE_PX on a side (`region_scales`): a face near the camera
costs no more than a far one. A region with a person whose face was not found, or a new
person, is read at full size, so that a small or new face is not lost to the scaling.
"""

from typing import Optional, Tuple

import numpy as np

from face_detection.core.face_association import TOP_SHARE

# the region over a person box: its top TOP_SHARE, grown on each side by this share of the
# box's width (a detector's box may cut hair or an ear; a face at the bottom of that part
# reaches below it)
PERSON_MARGIN = 0.15
# and by this many pixels more on every side: the detector scores a face near a crop's edge
# lower than in the whole frame (its receptive field reaches past the edge)
CONTEXT_PX = 32
# the region around a face of the frame before: grown by this many face sides on each side
FACE_MARGIN = 1.0
# regions are at least this many pixels on a side (the detector needs some context) and
# grown to multiples of the detector's stride, with image pixels rather than padding
MIN_SIDE = 96
SIZE_MULTIPLE = 32
# regions covering more than this share of the frame: one pass over the frame is as cheap
# (the detector's time follows the pixels read, plus a little per region)
FULL_FRAME_SHARE = 0.75
# a region whose persons all had a face on the frame before is scaled down so that the
# smallest of them is this many pixels on a side (CenterFace finds faces from about 10 px)
FACE_SIDE_PX = 32


def person_regions(person_xyxy: np.ndarray) -> np.ndarray:
    """[N, 4] float regions over the heads of the person boxes."""
    boxes = np.asarray(person_xyxy, np.float64).reshape(-1, 4)
    width = boxes[:, 2] - boxes[:, 0]
    margin = width * PERSON_MARGIN
    bottom = boxes[:, 1] + TOP_SHARE * (boxes[:, 3] - boxes[:, 1])
    return np.column_stack([boxes[:, 0] - margin, boxes[:, 1] - margin,
                            boxes[:, 2] + margin, bottom + margin])


def face_regions(face_xyxy: np.ndarray) -> np.ndarray:
    """[N, 4] float regions around the faces."""
    boxes = np.asarray(face_xyxy, np.float64).reshape(-1, 4)
    side = np.maximum(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1])[:, None]
    return boxes + np.hstack([-side, -side, side, side]) * FACE_MARGIN


def search_regions(person_xyxy: np.ndarray, previous_faces_xyxy: np.ndarray,
                   image_size: Tuple[int, int], face_side_px: Optional[float] = FACE_SIDE_PX
                   ) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """int [M, 4] x1, y1, x2, y2 regions of the image (width, height) and [M] the scale to
    read each at (region_scales; all 1 with `face_side_px` None), or None when reading the
    whole frame is as cheap. Regions may overlap where joining them would read more."""
    width, height = image_size
    context = np.array([-1, -1, 1, 1]) * CONTEXT_PX
    faces = np.asarray(previous_faces_xyxy, np.float64).reshape(-1, 4)
    regions = [_fitted(region + context, width, height)
               for region in person_regions(person_xyxy)]
    regions = [region for region in regions if region is not None]
    # a face of the frame before that a person's region holds is searched for there already
    unsearched = [face for face in faces if not any(_holds(region, face) for region in regions)]
    regions += [_fitted(region + context, width, height)
                for region in face_regions(np.array(unsearched).reshape(-1, 4))]
    regions = np.array(_merged([region for region in regions if region is not None], width,
                               height), np.int64).reshape(-1, 4)
    scales = (np.ones(len(regions)) if face_side_px is None else
              region_scales(regions, person_xyxy, faces, face_side_px))
    if pixels_read(regions, scales) > FULL_FRAME_SHARE * width * height:
        return None
    return regions, scales


def pixels_read(regions: np.ndarray, scales: np.ndarray) -> float:
    """The pixels the detector reads for `regions` read at `scales` (its cost follows them)."""
    regions = np.asarray(regions, np.float64).reshape(-1, 4)
    sizes = regions[:, 2:] - regions[:, :2]
    return float((sizes[:, 0] * sizes[:, 1] * np.square(scales)).sum())


def region_scales(regions: np.ndarray, person_xyxy: np.ndarray,
                  previous_faces_xyxy: np.ndarray,
                  face_side_px: float = FACE_SIDE_PX) -> np.ndarray:
    """[M] the scale (at most 1) each of `regions` can be read at: `face_side_px` over the
    smallest face of the frame before in it, when every person whose region it holds had a
    face there; 1 otherwise."""
    faces = np.asarray(previous_faces_xyxy, np.float64).reshape(-1, 4)
    face_centres = _centres(faces)
    face_sides = np.minimum(faces[:, 2] - faces[:, 0], faces[:, 3] - faces[:, 1])
    heads = person_regions(person_xyxy)
    unseen_heads = heads[~_holding(heads, face_centres).any(axis=1)]
    regions = np.asarray(regions, np.float64).reshape(-1, 4)
    holds_face = _holding(regions, face_centres) & (face_sides > 0)
    smallest = np.where(holds_face, face_sides, np.inf).min(axis=1, initial=np.inf)
    scaled = holds_face.any(axis=1) & ~_holding(regions, _centres(unseen_heads)).any(axis=1)
    return np.where(scaled, np.minimum(1.0, face_side_px / smallest), 1.0)


def _centres(boxes: np.ndarray) -> np.ndarray:
    return (boxes[:, :2] + boxes[:, 2:]) / 2


def _holding(regions: np.ndarray, points: np.ndarray) -> np.ndarray:
    """[M, P] whether each of the M regions holds each of the P points."""
    x, y = points[None, :, 0], points[None, :, 1]
    return ((regions[:, None, 0] <= x) & (x < regions[:, None, 2])
            & (regions[:, None, 1] <= y) & (y < regions[:, None, 3]))


def _fitted(region: np.ndarray, width: int, height: int) -> Optional[Tuple[int, int, int, int]]:
    """The region clipped to the image and grown to the sizes the detector reads, within the
    image; None when nothing of it is in the image."""
    x1, y1, x2, y2 = np.clip(region, 0, [width, height, width, height])
    if x2 - x1 < 1 or y2 - y1 < 1:
        return None
    (left, right), (top, bottom) = _span(x1, x2, width), _span(y1, y2, height)
    return left, top, right, bottom


def _span(start: float, end: float, limit: int) -> Tuple[int, int]:
    """[start, end) grown about its centre to a multiple of SIZE_MULTIPLE (at least MIN_SIDE)
    and shifted to lie within [0, limit); the whole [0, limit) when it would not fit."""
    size = max(MIN_SIDE, -(-int(np.ceil(end - start)) // SIZE_MULTIPLE) * SIZE_MULTIPLE)
    if size >= limit:
        return 0, limit
    first = int(round((start + end) / 2 - size / 2))
    first = min(max(first, 0), limit - size)
    return first, first + size


def _merged(regions, width: int, height: int):
    """Overlapping regions replaced by the region that holds both where that one is smaller
    than the two together (the detector's cost follows the pixels read), until no pair is."""
    regions = list(regions)
    while True:
        pair = next(((i, j, union) for i in range(len(regions))
                     for j in range(i + 1, len(regions))
                     if _overlap(regions[i], regions[j])
                     for union in [_union(regions[i], regions[j], width, height)]
                     if _area(union) <= _area(regions[i]) + _area(regions[j])), None)
        if pair is None:
            return regions
        i, j, union = pair
        regions[i] = union
        del regions[j]


def _union(a, b, width: int, height: int):
    return _fitted(np.array([min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]),
                             max(a[3], b[3])], np.float64), width, height)


def _area(region) -> int:
    return (region[2] - region[0]) * (region[3] - region[1])


def _holds(region, box) -> bool:
    return (region[0] <= box[0] and region[1] <= box[1] and box[2] <= region[2]
            and box[3] <= region[3])


def _overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
