"""The real labelled faces of ../shared/data/headpose_dev (AFLW2000-3D and CMU Panoptic
photographs with their datasets' yaw, pitch and roll, kept out of the repository), read in
place for scripts/bench headpose and the head-pose tests."""

import csv
from typing import Iterator, NamedTuple, Tuple

import numpy as np

from dec_bags.workspace import WORKSPACE
from face_detection.core.face_boxes import FaceBoxes
from face_detection.core.head_pose import HeadPose

DATA = WORKSPACE.parent / 'shared' / 'data' / 'headpose_dev'
# at large yaw the dataset's Euler split into pitch and roll is ill-conditioned; its README
# says leave these rows out of per-angle errors
ILL_CONDITIONED_FLAG = 'large_pitch_or_roll'


class LabelledFace(NamedTuple):
    file: str                        # relative to DATA
    label: HeadPose                  # in face_detection's convention (the dataset's own)
    centre: Tuple[float, float]      # of the labelled face box, image pixels
    ill_conditioned: bool


def labelled_faces() -> Iterator[LabelledFace]:
    with open(DATA / 'poses.csv') as table:
        for row in csv.DictReader(table):
            x, y, w, h = (float(v) for v in row['face_box_xywh'].strip('[]()')
                          .replace(',', ' ').split())
            yield LabelledFace(row['file'], HeadPose(float(row['yaw_deg']),
                                                     float(row['pitch_deg']),
                                                     float(row['roll_deg'])),
                               (x + w / 2, y + h / 2), ILL_CONDITIONED_FLAG in row['flags'])


def nearest_face(faces: FaceBoxes, centre: Tuple[float, float]) -> FaceBoxes:
    """Of the faces found (at least one), the one whose centre is nearest `centre`."""
    distance = np.abs((faces.xyxy[:, 0] + faces.xyxy[:, 2]) / 2 - centre[0]) + \
        np.abs((faces.xyxy[:, 1] + faces.xyxy[:, 3]) / 2 - centre[1])
    return faces.take([int(np.argmin(distance))])
