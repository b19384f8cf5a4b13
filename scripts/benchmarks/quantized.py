"""int8 models and smaller face inputs against the fp32 defaults, paired in one process.

    scripts/bench quantized [--frames 100] [--skip-person]

Each detector has one ONNX Runtime thread (open_session's options, as the nodes' default
`inferenceThreads: 1`); the variants take turns frame by frame on video_dev frames fitted
into 640x480, so that a shared machine's load falls on all alike. Per variant:
  - `latency_p50_ms` / `p90` of detect() (pre-processing, inference, decoding) and
    `speed_ratio`: the fp32 default's p50 over this one's;
  - person (NanoDet-m 384x512 against its provisioned int8, `provision.py --only
    person_detection_nanodet_m_384x512_int8`): latency only; its recall is scripts/bench
    detectors' (candidate nanodet_m_384x512_int8);
  - face (CenterFace at max_input_side 640, 512 and 416, fp32 and an int8 made here with
    scripts/models/quantize_static.py, calibrated on the generated people_walk scene):
    `photo_faces`: the fp32 640 model's faces on the real photos (real_people's, and the
    cameraman) found again (IoU >= 0.5); `lfw_in_camera_frame`: the 100 LFW faces at 50 px in
    640x480 frames, found / 100; `lfw_by_face_px`: the same faces at 30-42 px.
Prints one JSON line per model family.
"""

import argparse
import importlib.util
import json
import statistics
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import skimage.data

from dec_bags import real_people
from dec_common.core.onnx_sessions import open_session
from face_detection.core.centerface_detector import CenterFaceDetector
from face_detection.core.face_boxes import iou_matrix
from person_detection.core.detectors import load_detector
from person_detection.person_detection_parameters import PARAMETERS

WORKSPACE = Path(__file__).resolve().parents[2]
PERSON_FP32 = WORKSPACE / 'person_detection/models/person_detection_nanodet_m_384x512.onnx'
PERSON_INT8 = WORKSPACE / 'person_detection/models/person_detection_nanodet_m_384x512_int8.onnx'
CENTERFACE = WORKSPACE / 'face_detection/models/face_detection_centerface.onnx'
FACE_CONFIDENCE = 0.5   # sixdrepnetConfidence's default
FACE_SIDES = (640, 512, 416)
# as the person int8 entry in manifest.yaml, but without reduce_range: with it CenterFace
# lost small LFW faces (99 and 97 of 100 at 640 and 512)
FACE_QUANTIZE = {'format': 'QOperator', 'activations': 'QUInt8', 'weights': 'QInt8',
                 'per_channel': True, 'reduce_range': False,
                 'calibration': {'scenario': 'people_walk', 'frames': 45, 'seed': 0,
                                 'preprocess': 'face_detection', 'max_input_side': 640}}
LFW_FACE_PX = (30, 34, 38, 42, 50)
DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}


def paired_latencies(run_by_name, frames):
    """{name: detect() milliseconds per frame}, the variants taking turns on each frame."""
    for run in run_by_name.values():   # warm-up
        run(frames[0])
    latencies = {name: [] for name in run_by_name}
    for frame in frames:
        for name, run in run_by_name.items():
            started = time.perf_counter()
            run(frame)
            latencies[name].append((time.perf_counter() - started) * 1000)
    return latencies


def latency_rows(latencies, baseline):
    base = statistics.median(latencies[baseline])
    return {name: {'latency_p50_ms': round(statistics.median(values), 1),
                   'latency_p90_ms': round(float(np.percentile(values, 90)), 1),
                   'speed_ratio': round(base / statistics.median(values), 2)}
            for name, values in latencies.items()}


def faces_matched(reference, found, min_iou=0.5):
    """How many reference faces a found face overlaps by `min_iou`, each taken once."""
    if len(reference) == 0 or len(found) == 0:
        return 0
    iou = iou_matrix(found.xyxy, reference.xyxy)
    taken = set()
    for index in np.argsort(-found.confidence):
        free = [(iou[index, t], t) for t in range(len(reference)) if t not in taken]
        best = max(free, default=(0.0, -1))
        if best[0] >= min_iou:
            taken.add(best[1])
    return len(taken)


def lfw_frames(face_px):
    """The 100 LFW faces scaled to `face_px`, laid out in 640x480 grey frames, with each
    face's centre."""
    faces = skimage.data.lfw_subset()[:100]
    cell = face_px + 12
    per_frame = (640 // cell) * (480 // cell)
    frames = []
    for first in range(0, len(faces), per_frame):
        canvas = np.full((480, 640), 0.5)
        centres = []
        for slot, face in enumerate(faces[first:first + per_frame]):
            top, left = 6 + (slot // (640 // cell)) * cell, 6 + (slot % (640 // cell)) * cell
            canvas[top:top + face_px, left:left + face_px] = cv2.resize(
                face, (face_px, face_px), interpolation=cv2.INTER_CUBIC)
            centres.append((left + face_px / 2, top + face_px / 2))
        frames.append((cv2.cvtColor((canvas * 255).astype(np.uint8), cv2.COLOR_GRAY2BGR),
                       np.array(centres)))
    return frames


def lfw_found(detector, frames, face_px):
    found = 0
    for image, centres in frames:
        boxes = detector.detect(image).xyxy
        box_centres = (boxes[:, :2] + boxes[:, 2:]) / 2
        for x, y in centres:
            found += bool(len(boxes) and (np.hypot(box_centres[:, 0] - x, box_centres[:, 1] - y)
                                          < face_px / 3).any())
    return found


def person_rows(frames):
    if not PERSON_INT8.is_file():
        return {'missing': f'{PERSON_INT8}: .venv/bin/python scripts/models/provision.py '
                           '--only person_detection_nanodet_m_384x512_int8'}
    detectors = {'fp32': load_detector(PERSON_FP32, 1), 'int8': load_detector(PERSON_INT8, 1)}
    person = np.array([0])
    runs = {name: (lambda frame, d=detector: d.detect(
        frame, DEFAULTS['confidenceThreshold'], person, DEFAULTS['nmsThreshold']))
        for name, detector in detectors.items()}
    return latency_rows(paired_latencies(runs, frames), 'fp32')


def face_rows(frames, folder: Path):
    spec = importlib.util.spec_from_file_location(
        'quantize_static', WORKSPACE / 'scripts' / 'models' / 'quantize_static.py')
    quantize_static = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(quantize_static)
    int8 = folder / 'centerface_int8.onnx'
    quantize_static.quantize(CENTERFACE, int8, FACE_QUANTIZE)
    detectors = {f'{kind}_{side}': CenterFaceDetector(open_session(path, 1), path,
                                                      FACE_CONFIDENCE, side)
                 for kind, path in (('fp32', CENTERFACE), ('int8', int8)) for side in FACE_SIDES}
    rows = latency_rows(paired_latencies({n: d.detect for n, d in detectors.items()}, frames),
                        'fp32_640')
    photos = real_people.camera_photos()
    from dec_bags import face_media as media
    photos['cameraman'] = real_people.fit_into_camera(media.cameraman())
    reference = {name: detectors['fp32_640'].detect(frame) for name, (frame, _b) in
                 photos.items()}
    lfw = {px: lfw_frames(px) for px in LFW_FACE_PX}
    for name, detector in detectors.items():
        matched = {photo: faces_matched(reference[photo], detector.detect(frame))
                   for photo, (frame, _b) in photos.items()}
        rows[name]['photo_faces'] = (f'{sum(matched.values())}/'
                                     f'{sum(len(r) for r in reference.values())}')
        by_px = {px: lfw_found(detector, lfw[px], px) for px in LFW_FACE_PX}
        rows[name]['lfw_in_camera_frame'] = f'{by_px.pop(50)}/100'
        rows[name]['lfw_by_face_px'] = {f'{px}px': f'{n}/100' for px, n in by_px.items()}
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--frames', type=int, default=100,
                        help='video_dev frames timed (from frame 300: a person in view)')
    parser.add_argument('--skip-person', action='store_true')
    args = parser.parse_args(argv)
    frames = list(real_people.video_frames(first=300, count=args.frames))
    if not args.skip_person:
        print(json.dumps({'benchmark': 'quantized', 'model': 'nanodet_m_384x512', 'threads': 1,
                          'frames': len(frames), 'variants': person_rows(frames)}), flush=True)
    with tempfile.TemporaryDirectory(prefix='bench_quantized_') as folder:
        print(json.dumps({'benchmark': 'quantized', 'model': 'centerface', 'threads': 1,
                          'frames': len(frames), 'calibration': FACE_QUANTIZE['calibration'],
                          'variants': face_rows(frames, Path(folder))}), flush=True)


if __name__ == '__main__':
    main()
