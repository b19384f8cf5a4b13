"""Faces searched for where the person boxes are (`faceSearchArea: persons`, the default)
against the whole frame (`frame`), on real images, both in one run.

    scripts/bench face_regions [--video-step 1]

Real data only (dec_bags.real_people): the photos that packages ship, each held before the
camera for 1 s (15 frames), and every frame of the video_dev video (with `--video-step N`
every Nth: the face pipelines then see only those), fitted into 640x480. The person boxes are those person_detection publishes with its packaged
configuration (the default model on one thread, confidenceThreshold, then the project's
PersonTracker); each sequence has its own face pipeline, as the node keeps last frame's faces.
Per set (photos, video):
  - `faces_frame`, `faces_persons`: faces found by each search (summed over frames; photos:
    the last of the 15 frames);
  - `tied_frame`, `tied_persons`: of those, faces tied to a person box;
  - `frame_faces_found_by_persons`: faces of the whole-frame search that the persons search
    also finds (IoU >= 0.5), and `tied_frame_faces_found_by_persons` for the tied ones;
  - `pixels_read`: the persons search's pixels over the whole frame's (regions where the
    frame is read whole count as 1);
  - `find_p50_ms_frame`, `find_p50_ms_persons`: FacePipeline.find (detector and head poses)
    per frame, the two searches taking turns frame by frame.
Prints one JSON line.
"""

import argparse
import json
import statistics
import time

import numpy as np

from dec_bags import real_people
from dec_common.core.models import resolve_model
from face_detection.core.face_association import associate
from face_detection.core.face_boxes import areas, iou_matrix
from face_detection.core.face_detector import load_face_detector
from face_detection.core.face_pipeline import FacePipeline
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from face_detection.face_detection_parameters import PARAMETERS as FACE_PARAMETERS
from person_detection.core.detectors import class_ids_for, load_detector
from person_detection.core.tracking import PersonTracker
from person_detection.person_detection_parameters import PARAMETERS as PERSON_PARAMETERS

PERSON = {spec.name: spec.default for spec in PERSON_PARAMETERS}
FACE = {spec.name: spec.default for spec in FACE_PARAMETERS}
STILL_FRAMES = 15
FOUND_IOU = 0.5


class Measure:
    """Both searches on each frame of one set, and their sums."""

    def __init__(self, detector, head_pose):
        self._models = (detector, head_pose)
        self.counts = dict.fromkeys(('frames', 'faces_frame', 'faces_persons', 'tied_frame',
                                     'tied_persons', 'frame_faces_found_by_persons',
                                     'tied_frame_faces_found_by_persons'), 0)
        self.pixels_read, self.times = [], {'frame': [], 'persons': []}
        self.new_sequence()

    def new_sequence(self):
        """Fresh pipelines (no faces of a frame before), for the next photo or video."""
        self._pipelines = {area: FacePipeline(*self._models, FACE['sixdrepnetHeadposeAngle'])
                           for area in ('frame', 'persons')}

    def frame(self, bgr, persons_xyxy, count=True):
        found = {}
        for area, pipeline in self._pipelines.items():
            started = time.perf_counter()
            found[area] = pipeline.find(bgr, persons_xyxy if area == 'persons' else None)
            self.times[area].append((time.perf_counter() - started) * 1000)
        if not count:
            return
        whole, regions = found['frame'], found['persons']
        tied = {area: [person is not None for person in associate(f.boxes.xyxy, persons_xyxy)]
                for area, f in found.items()}
        also = (iou_matrix(whole.boxes.xyxy, regions.boxes.xyxy).max(axis=1) >= FOUND_IOU
                if len(whole.boxes) and len(regions.boxes) else np.zeros(len(whole.boxes), bool))
        self.counts['frames'] += 1
        for area in ('frame', 'persons'):
            self.counts[f'faces_{area}'] += len(found[area].boxes)
            self.counts[f'tied_{area}'] += sum(tied[area])
        self.counts['frame_faces_found_by_persons'] += int(also.sum())
        self.counts['tied_frame_faces_found_by_persons'] += int(
            sum(a and t for a, t in zip(also, tied['frame'])))
        read = regions.regions
        self.pixels_read.append(
            1.0 if read is None else float(areas(read).sum()) / (bgr.shape[0] * bgr.shape[1]))

    def result(self):
        return dict(self.counts, pixels_read=round(statistics.mean(self.pixels_read), 3),
                    **{f'find_p50_ms_{area}': round(statistics.median(times), 1)
                       for area, times in self.times.items()})


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--video-step', type=int, default=1)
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
                             PERSON['matchThreshold'], PERSON['frameRate'],
                             PERSON['trackConfirmationFrames'])

    def published(track, bgr):
        found = person_detector.detect(bgr, PERSON['confidenceThreshold'], targets,
                                       PERSON['nmsThreshold'])
        return track.update(found).xyxy

    result = {'benchmark': 'face_regions', 'video_step': args.video_step}
    photos = Measure(detector, head_pose)
    for frame, _truth in real_people.camera_photos().values():
        photos.new_sequence()
        track = tracker()
        for index in range(STILL_FRAMES):
            photos.frame(frame, published(track, frame), count=index == STILL_FRAMES - 1)
    result['photos'] = photos.result()
    video = Measure(detector, head_pose)
    track = tracker()
    for index, frame in enumerate(real_people.video_frames()):
        persons = published(track, frame)
        if index % args.video_step == 0:
            video.frame(frame, persons)
    result['video'] = video.result()
    print(json.dumps(result))


if __name__ == '__main__':
    main()
