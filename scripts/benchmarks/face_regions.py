"""Faces searched for where the person boxes are (`faceSearchArea: persons`, the default)
against the whole frame (`frame`), on real images, both in one run.

    scripts/bench face_regions [--video-step 1] [--face-side-px 32]

Real data only (dec_bags.real_people): the photos that packages ship, each held before the
camera for 1 s (15 frames), and every frame of the video_dev video (with `--video-step N`
every Nth: the face pipelines then see only those), fitted into 640x480. The person boxes are those person_detection publishes with its packaged
configuration (the default model on one thread, confidenceThreshold, then the project's
PersonTracker); each sequence has its own face pipeline, as the node keeps last frame's faces.
Three searches: `frame`; `persons`, the regions scaled down where their faces are known (to
`--face-side-px`, the node's FACE_SIDE_PX by default); `persons_full_size`, the regions read
at full size (before 2026-12-19). Per set (photos, video) and search:
  - `faces_<search>`: faces found (summed over frames; photos: the last of the 15 frames);
  - `tied_<search>`: of those, faces tied to a person box;
  - `frame_faces_found_by_<search>`: faces of the whole-frame search that this search also
    finds (IoU >= 0.5), and `tied_frame_faces_found_by_<search>` for the tied ones;
  - `pixels_read_<search>`: the pixels the detector reads over the whole frame's (a region
    read scaled by s counts s^2 of its pixels; the frame read whole counts 1);
  - `find_p50_ms_<search>`: FacePipeline.find (detector and head poses) per frame, the
    searches taking turns frame by frame.
Prints one JSON line.
"""

import argparse
import json
import statistics
import time

import numpy as np

from dec_bags import real_people
from dec_common.core.camera_parameters import camera_frame_rate
from dec_common.core.models import resolve_model
from face_detection.core.face_association import associate
from face_detection.core.face_boxes import iou_matrix
from face_detection.core.face_detector import load_face_detector
from face_detection.core.face_pipeline import FacePipeline
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from face_detection.core.search_regions import FACE_SIDE_PX, pixels_read
from face_detection.face_detection_parameters import PARAMETERS as FACE_PARAMETERS
from person_detection.core.detectors import class_ids_for, load_detector
from person_detection.core.tracking import PersonTracker
from person_detection.person_detection_parameters import PARAMETERS as PERSON_PARAMETERS

PERSON = {spec.name: spec.default for spec in PERSON_PARAMETERS}
FACE = {spec.name: spec.default for spec in FACE_PARAMETERS}
STILL_FRAMES = 15
FOUND_IOU = 0.5
AREAS = ('frame', 'persons', 'persons_full_size')


class Measure:
    """The searches on each frame of one set, and their sums."""

    def __init__(self, detector, head_pose, face_side_px):
        self._models = (detector, head_pose)
        self._face_side_px = face_side_px
        self.counts = {'frames': 0}
        for area in AREAS:
            self.counts.update({f'faces_{area}': 0, f'tied_{area}': 0})
        for area in AREAS[1:]:
            self.counts.update({f'frame_faces_found_by_{area}': 0,
                                f'tied_frame_faces_found_by_{area}': 0})
        self.pixels_read = {area: [] for area in AREAS[1:]}
        self.times = {area: [] for area in AREAS}
        self.new_sequence()

    def new_sequence(self):
        """Fresh pipelines (no faces of a frame before), for the next photo or video."""
        angle = FACE['sixdrepnetHeadposeAngle']
        self._pipelines = {
            'frame': FacePipeline(*self._models, angle),
            'persons': FacePipeline(*self._models, angle, self._face_side_px),
            'persons_full_size': FacePipeline(*self._models, angle, None)}

    def frame(self, bgr, persons_xyxy, count=True):
        found = {}
        for area, pipeline in self._pipelines.items():
            started = time.perf_counter()
            found[area] = pipeline.find(bgr, None if area == 'frame' else persons_xyxy)
            self.times[area].append((time.perf_counter() - started) * 1000)
        if not count:
            return
        tied = {area: [person is not None for person in associate(f.boxes.xyxy, persons_xyxy)]
                for area, f in found.items()}
        self.counts['frames'] += 1
        whole = found['frame']
        for area in AREAS:
            self.counts[f'faces_{area}'] += len(found[area].boxes)
            self.counts[f'tied_{area}'] += sum(tied[area])
        for area in AREAS[1:]:
            regions = found[area]
            also = (iou_matrix(whole.boxes.xyxy, regions.boxes.xyxy).max(axis=1) >= FOUND_IOU
                    if len(whole.boxes) and len(regions.boxes)
                    else np.zeros(len(whole.boxes), bool))
            self.counts[f'frame_faces_found_by_{area}'] += int(also.sum())
            self.counts[f'tied_frame_faces_found_by_{area}'] += int(
                sum(a and t for a, t in zip(also, tied['frame'])))
            self.pixels_read[area].append(
                1.0 if regions.regions is None else
                pixels_read(regions.regions, regions.scales) / (bgr.shape[0] * bgr.shape[1]))

    def result(self):
        return dict(self.counts,
                    **{f'pixels_read_{area}': round(statistics.mean(shares), 3)
                       for area, shares in self.pixels_read.items()},
                    **{f'find_p50_ms_{area}': round(statistics.median(times), 1)
                       for area, times in self.times.items()})


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--video-step', type=int, default=1)
    parser.add_argument('--face-side-px', type=float, default=FACE_SIDE_PX,
                        help='the side the persons search scales known faces to')
    args = parser.parse_args(argv)
    person_detector = load_detector(
        resolve_model('person_detection', PERSON['modelFile'], 'modelFile', ''), threads=1)
    targets = class_ids_for(person_detector.class_names, PERSON['targetClasses'])
    detector = load_face_detector(
        resolve_model('face_detection', FACE['faceDetectorModel'], 'faceDetectorModel', ''),
        FACE['sixdrepnetConfidence'])
    head_pose = load_head_pose_estimator(
        resolve_model('face_detection', FACE['headPoseModel'], 'headPoseModel', ''))

    def tracker():
        return PersonTracker(PERSON['trackThreshold'], PERSON['trackBuffer'],
                             PERSON['matchThreshold'],
                             camera_frame_rate('realsense', PERSON['frameRate']),
                             PERSON['trackConfirmationFrames'])

    def published(track, bgr):
        found = person_detector.detect(bgr, PERSON['confidenceThreshold'], targets,
                                       PERSON['nmsThreshold'])
        return track.update(found).xyxy

    result = {'benchmark': 'face_regions', 'video_step': args.video_step,
              'face_side_px': args.face_side_px}
    photos = Measure(detector, head_pose, args.face_side_px)
    for frame, _truth in real_people.camera_photos().values():
        photos.new_sequence()
        track = tracker()
        for index in range(STILL_FRAMES):
            photos.frame(frame, published(track, frame), count=index == STILL_FRAMES - 1)
    result['photos'] = photos.result()
    video = Measure(detector, head_pose, args.face_side_px)
    track = tracker()
    for index, frame in enumerate(real_people.video_frames()):
        persons = published(track, frame)
        if index % args.video_step == 0:
            video.frame(frame, persons)
    result['video'] = video.result()
    print(json.dumps(result))


if __name__ == '__main__':
    main()
