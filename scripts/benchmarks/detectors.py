"""Person detectors on real images: the candidates side by side, all measured in one run.

    scripts/bench detectors [--candidates A,B ...] [--threads 2] [--video-frames N]
                            [--track-threshold T] [--confirmation-frames N]
                            [--detection-interval N]

Real data only (scripts/dec_bags/real_people.py): photos that packages ship, with
hand-checked person boxes, and the video_dev video of six people walking one at a time, each
fitted into 640x480 as the camera would give it. Per candidate:
  - `photos_found`: per photo, people found / people present (+ detections matching nobody),
    at the score where the node starts a track (trackThreshold) and at 0.3; found = a
    detection with IoU >= 0.5 against a hand-checked box, each box matched once;
    `group_recall`, `group_recall_at_0.3`: over the photos of several people;
  - `photos_tracked`: per photo, people / boxes matching nobody that the node publishes with
    a track id when the photo is its camera image for 1 s (15 frames, the tracker's
    confirmation included); `group_recall_tracked` over the group photos;
  - `video_well_in_view`: the share of the frames with a person well in view in which the
    node would publish a person (detections from confidenceThreshold through the project's
    PersonTracker with the node's default parameters), `video_ids` the track ids it gives
    the six people, `video_frames_empty_published`: frames with nobody in view that get a
    person; all three with the detector on one frame in `--detection-interval` (the node's
    detectionInterval, the tracker predicting between) and, as the baseline, on every frame
    (`every_frame`); `predicted_iou_p50` / `p10`: on the frames between, each predicted box's
    IoU with the best detection (from trackThreshold) the detector gives on that frame;
  - `latency_p50_ms` / `p90`: detect() per 640x480 frame (pre-processing, inference, decoding,
    NMS) on the video frames, the candidates taking turns frame by frame so that a shared
    machine's load falls on all alike.
Candidates whose model file is missing are listed with the provisioning command. Prints one
JSON line per candidate, then a summary line.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import supervision as sv

from dec_bags import real_people
from dec_common.core.camera_parameters import camera_frame_rate
from dec_common.core.onnx_sessions import ModelLoadError, open_session
from person_detection.core.detectors import (COCO_CLASSES, Detector, NanoDetDetector, load_detector,
                                        nms_per_class)
from person_detection.core.tracking import PersonTracker
from person_detection.person_detection_parameters import PARAMETERS

MODELS = Path(__file__).resolve().parents[2] / 'person_detection' / 'models'
DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}
LOW_SCORE = 0.3
STILL_FRAMES = 15   # a photo held in front of the camera for 1 s
NMS_IOU = DEFAULTS['nmsThreshold']


def nanodet_at(height: int, width: int, threads: int, folder: Path) -> Detector:
    """The provisioned NanoDet-m with its input fixed at height x width (free_input_dims)."""
    source = MODELS / 'person_detection_nanodet_m.onnx'
    target = folder / f'nanodet_{height}x{width}.onnx'
    subprocess.run([sys.executable, str(Path(__file__).resolve().parents[1] / 'models' /
                                        'free_input_dims.py'), str(source), str(target),
                    '1', '3', str(height), str(width)], check=True)
    return NanoDetDetector(open_session(target, threads), COCO_CLASSES)


class Tiled:
    """A detector run on the whole frame and on its left and right squares (480x480 of a
    640x480 frame, overlapping), the boxes merged by NMS: people are larger in the squares."""

    def __init__(self, detector: Detector):
        self.detector = detector
        self.class_names = detector.class_names

    def detect(self, bgr, threshold, class_filter, iou):
        height, width = bgr.shape[:2]
        parts = [(0, bgr), (0, bgr[:, :height]), (width - height, bgr[:, width - height:])]
        found = []
        for left, image in parts:
            part = self.detector.detect(np.ascontiguousarray(image), threshold, class_filter,
                                        iou)
            found.append(sv.Detections(xyxy=part.xyxy + [left, 0, left, 0],
                                       confidence=part.confidence, class_id=part.class_id))
        merged = sv.Detections.merge(found)
        kept = nms_per_class(merged.xyxy, merged.confidence, merged.class_id, iou)
        return merged[kept]


def candidates(threads: int, folder: Path):
    """{name: (detector or None, why missing)} in the order measured."""
    def provisioned(entry):
        try:
            return load_detector(MODELS / f'{entry}.onnx', threads), ''
        except ModelLoadError as error:
            return None, (f'{error}; .venv/bin/python scripts/models/provision.py --only '
                          f'{entry}')
    # NanoDet-m at its training size 416x416 (the previous default) and at larger inputs,
    # all made from the provisioned default
    nanodet, why = provisioned('person_detection_nanodet_m')
    found = {}
    for height, width in ((416, 416), (384, 512), (416, 544), (448, 608), (480, 640)):
        found[f'nanodet_m_{height}x{width}'] = (
            nanodet_at(height, width, threads, folder) if nanodet else None, why)
    found['nanodet_m_416x416_tiled'] = (Tiled(nanodet) if nanodet else None, why)
    for name, entry in (('nanodet_m_384x512_int8', 'person_detection_nanodet_m_384x512_int8'),
                        ('centernet_512', 'person_detection_centernet'),
                        ('movenet_multipose_256x320', 'person_detection_movenet_multipose'),
                        ('fall_yolov8s_640', 'person_detection_fall_yolov8s')):
        found[name] = provisioned(entry)
    return found


def person_filter(detector):
    """The class ids that are people for `detector` (all of a people-only model's)."""
    names = detector.class_names
    return None if 'person' not in names else np.array([names.index('person')])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--candidates', help='comma-separated names (default: all)')
    parser.add_argument('--threads', type=int, default=2,
                        help='ONNX Runtime threads (2: what the node\'s inferenceThreads 0 '
                             'gives on 2 cores)')
    parser.add_argument('--video-frames', type=int, default=None,
                        help='the first N frames of the video only (default: all 1394)')
    parser.add_argument('--track-threshold', type=float, default=DEFAULTS['trackThreshold'],
                        help='the tracker\'s trackThreshold (default: the node\'s)')
    parser.add_argument('--confirmation-frames', type=int,
                        default=DEFAULTS['trackConfirmationFrames'],
                        help='the tracker\'s trackConfirmationFrames (default: the node\'s)')
    parser.add_argument('--detection-interval', type=int,
                        default=DEFAULTS['detectionInterval'],
                        help='the node\'s detectionInterval on the video (default: the node\'s)')
    args = parser.parse_args(argv)
    new_track_score = args.track_threshold

    def tracker():
        return PersonTracker(args.track_threshold, DEFAULTS['trackBuffer'],
                             DEFAULTS['matchThreshold'],
                             camera_frame_rate('realsense', DEFAULTS['frameRate']),
                             args.confirmation_frames)
    with tempfile.TemporaryDirectory(prefix='bench_detectors_') as folder:
        chosen = candidates(args.threads, Path(folder))   # sessions keep the models loaded
    if args.candidates:
        chosen = {n: chosen[n] for n in args.candidates.split(',')}
    missing = {n: why for n, (d, why) in chosen.items() if d is None}
    detectors = {n: d for n, (d, _why) in chosen.items() if d is not None}
    filters = {n: person_filter(d) for n, d in detectors.items()}
    lowest = min(DEFAULTS['confidenceThreshold'], LOW_SCORE)

    photos = real_people.camera_photos()
    photo_results = {n: {} for n in detectors}
    photo_tracked = {n: {} for n in detectors}
    for photo, (frame, truth) in photos.items():
        for name, detector in detectors.items():
            found = detector.detect(frame, lowest, filters[name], NMS_IOU)
            photo_results[name][photo] = {
                f'{score:g}': real_people.people_found(
                    truth, found.xyxy[found.confidence >= score],
                    found.confidence[found.confidence >= score])
                for score in (new_track_score, LOW_SCORE)}
            still = tracker()
            for _ in range(STILL_FRAMES):
                tracked = still.update(
                    found[found.confidence >= DEFAULTS['confidenceThreshold']])
            photo_tracked[name][photo] = real_people.people_found(
                truth, tracked.xyxy, tracked.confidence)

    trackers = {n: (tracker(), tracker()) for n in detectors}   # at the interval, every frame
    published = {n: ([], []) for n in detectors}   # per frame: the track ids published
    predicted_iou = {n: [] for n in detectors}
    latencies = {n: [] for n in detectors}
    for index, frame in enumerate(real_people.video_frames(count=args.video_frames)):
        size = (frame.shape[1], frame.shape[0])
        for name, detector in detectors.items():
            started = time.perf_counter()
            found = detector.detect(frame, DEFAULTS['confidenceThreshold'], filters[name],
                                    NMS_IOU)
            latencies[name].append((time.perf_counter() - started) * 1000)
            at_interval, every_frame = trackers[name]
            if index % args.detection_interval == 0:
                tracked = at_interval.update(found)
            else:
                tracked = at_interval.predict(size)
                confident = found.xyxy[found.confidence >= args.track_threshold]
                if len(tracked) and len(confident):
                    predicted_iou[name].extend(
                        real_people.box_iou(tracked.xyxy, confident).max(axis=1).tolist())
            published[name][0].append(tracked.tracker_id.tolist())
            published[name][1].append(every_frame.update(found).tracker_id.tolist())

    frames = len(next(iter(published.values()), ([], []))[0])
    well = real_people.well_in_view(0, frames - 1)
    in_view = {i for start, end in real_people.PEOPLE_IN_VIEW for i in range(start, end + 1)}

    def video_measures(ids):
        return {'video_well_in_view': round(sum(1 for i, _p in well if ids[i]) / len(well), 3)
                if well else None,
                'video_ids': len({t for frame_ids in ids for t in frame_ids}),
                'video_frames_empty_published': sum(1 for i in range(frames)
                                                    if i not in in_view and ids[i])}
    summary = {}
    for name in detectors:
        ious = predicted_iou[name]
        results = photo_results[name]
        group = [results[p][f'{new_track_score:g}'] for p in real_people.GROUP_PHOTOS
                 if p in results]
        group_low = [results[p][f'{LOW_SCORE:g}'] for p in real_people.GROUP_PHOTOS
                     if p in results]
        present = sum(len(photos[p][1]) for p in real_people.GROUP_PHOTOS if p in photos)
        group_tracked = [photo_tracked[name][p] for p in real_people.GROUP_PHOTOS
                         if p in results]
        row = {
            'benchmark': 'detectors', 'candidate': name, 'threads': args.threads,
            'track_threshold': args.track_threshold,
            'confirmation_frames': args.confirmation_frames,
            'photos_found': {p: {s: f'{f}/{len(photos[p][1])} (+{x})' for s, (f, x) in r.items()}
                             for p, r in results.items()},
            'photos_tracked': {p: f'{f}/{len(photos[p][1])} (+{x})'
                               for p, (f, x) in photo_tracked[name].items()},
            'group_recall': round(sum(f for f, _ in group) / present, 3) if present else None,
            'group_recall_at_0.3': (round(sum(f for f, _ in group_low) / present, 3)
                                    if present else None),
            'group_recall_tracked': (round(sum(f for f, _ in group_tracked) / present, 3)
                                     if present else None),
            'video_frames': frames,
            'detection_interval': args.detection_interval,
            **video_measures(published[name][0]),
            'every_frame': video_measures(published[name][1]),
            'predicted_iou_p50': round(statistics.median(ious), 3) if ious else None,
            'predicted_iou_p10': round(float(np.percentile(ious, 10)), 3) if ious else None,
            'latency_p50_ms': round(statistics.median(latencies[name]), 1),
            'latency_p90_ms': round(float(np.percentile(latencies[name], 90)), 1),
        }
        summary[name] = {k: row[k] for k in ('group_recall', 'group_recall_tracked',
                                              'video_well_in_view', 'video_ids',
                                              'video_frames_empty_published', 'every_frame',
                                              'predicted_iou_p50', 'latency_p50_ms')}
        print(json.dumps(row), flush=True)
    print(json.dumps({'benchmark': 'detectors', 'summary': summary,
                      'new_track_score': new_track_score, 'missing': missing,
                      'photos': sorted(photos)}))


if __name__ == '__main__':
    main()
