"""Score a replay's outputs against the bag's ground truth or against a previous run.

    scripts/compare RUN (--truth BAG.truth.json | --reference OLD_RUN) [--json]
                    [--threshold NAME=VALUE ...]

Prints one row per metric (value, bound, pass) and exits 1 when a metric is past its bound.
Against the truth: person recall and precision (IoU >= 0.3 with the visible box), id
switches, 3-D position error, mutual-gaze agreement with the face's photo, WER of the
transcripts, azimuth error during speech. Against a run: the same measured between the two
runs (boxes matched by IoU on the same frames), plus the per-topic message counts.
"""

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from dec_bags.run_outputs import Box, RunOutputs, read_outputs
from dec_bags.word_error_rate import word_error_rate

MATCH_IOU = 0.3
# a person less visible than this is not required to be found
MAX_OCCLUSION = 0.5
# azimuth estimates stamped up to this long after an utterance still belong to it
AZIMUTH_TAIL_S = 0.6

# name: (bound, 'min' | 'max')
TRUTH_BOUNDS = {'person_recall': (0.8, 'min'), 'person_precision': (0.8, 'min'),
                'id_switches': (3, 'max'), 'position_error_m': (0.3, 'max'),
                'gaze_agreement': (0.8, 'min'), 'wer': (0.35, 'max'),
                'azimuth_error_deg': (15.0, 'max')}
RUN_BOUNDS = {'person_agreement': (0.95, 'min'), 'id_switches': (0, 'max'),
              'position_error_m': (0.05, 'max'), 'gaze_agreement': (0.95, 'min'),
              'wer': (0.1, 'max'), 'azimuth_error_deg': (5.0, 'max'),
              'count_change': (0.05, 'max')}


def iou(a: Tuple[float, ...], b: Tuple[float, ...]) -> float:
    width = min(a[2], b[2]) - max(a[0], b[0])
    height = min(a[3], b[3]) - max(a[1], b[1])
    if width <= 0 or height <= 0:
        return 0.0
    inter = width * height
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def corners(box: Box) -> Tuple[float, ...]:
    return box.x0, box.y0, box.x1, box.y1


def match(left: Sequence[Tuple[float, ...]], right: Sequence[Tuple[float, ...]]):
    """Greedy one-to-one pairs (i, j) by decreasing IoU, each at least MATCH_IOU."""
    pairs = sorted(((iou(a, b), i, j) for i, a in enumerate(left)
                    for j, b in enumerate(right)), reverse=True)
    used_left, used_right, matched = set(), set(), []
    for overlap, i, j in pairs:
        if overlap >= MATCH_IOU and i not in used_left and j not in used_right:
            used_left.add(i)
            used_right.add(j)
            matched.append((i, j))
    return matched


def angle_error(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _mean(values: List[float]) -> float:
    return sum(values) / len(values) if values else float('nan')


def _switches(labels_by_key: Dict[str, List[str]]) -> int:
    return sum(sum(1 for a, b in zip(seq, seq[1:]) if a != b)
               for seq in labels_by_key.values())


def _distance(a, b) -> Optional[float]:
    if not all(math.isfinite(v) for v in (*a, *b)):
        return None
    return math.dist(a, b)


def score_against_truth(run: RunOutputs, truth: dict) -> Dict[str, float]:
    metrics: Dict[str, float] = {}
    if truth.get('video'):
        video = truth['video']
        frontal = {a['id']: a['faces_camera'] for a in video['actors']}
        found = expected = detected = 0
        labels: Dict[str, List[str]] = {}
        errors, gaze = [], []
        for frame in video['frames']:
            people = [p for p in frame['people'] if p['occluded_fraction'] < MAX_OCCLUSION]
            boxes = run.persons.get(frame['stamp_ns'], [])
            expected, detected = expected + len(people), detected + len(boxes)
            for i, j in match([tuple(p['visible_box']) for p in people],
                              [corners(b) for b in boxes]):
                found += 1
                labels.setdefault(people[i]['id'], []).append(boxes[j].label)
                error = _distance(boxes[j].position, people[i]['position'])
                errors += [] if error is None else [error]
            for face in run.faces.get(frame['stamp_ns'], []):
                owner = _owner(face, frame['people'])
                if owner is not None:
                    gaze.append(face.gaze == frontal[owner])
        metrics.update(person_recall=found / max(expected, 1),
                       person_precision=found / max(detected, 1),
                       id_switches=_switches(labels), position_error_m=_mean(errors),
                       gaze_agreement=_mean([float(g) for g in gaze]))
    if truth.get('audio'):
        segments = truth['audio']['segments']
        metrics['wer'] = word_error_rate([' '.join(s['text'] for s in segments)],
                                         [' '.join(text for _, text in run.transcripts)])
        errors = []
        for stamp, azimuth, _confidence in run.azimuths:
            t = (stamp - truth['start_ns']) / 1e9
            for segment in segments:
                if segment['start_s'] <= t <= segment['end_s'] + AZIMUTH_TAIL_S:
                    errors.append(angle_error(azimuth, segment['azimuth_deg']))
        metrics['azimuth_error_deg'] = _mean(errors)
    return metrics


def _owner(face: Box, people: List[dict]) -> Optional[str]:
    """The truth person whose visible box holds the face centre in its upper half."""
    u, v = (face.x0 + face.x1) / 2, (face.y0 + face.y1) / 2
    for person in people:
        x0, y0, x1, y1 = person['visible_box']
        if x0 <= u <= x1 and y0 <= v <= (y0 + y1) / 2:
            return person['id']
    return None


def score_against_run(run: RunOutputs, reference: RunOutputs) -> Dict[str, float]:
    matched = total = 0
    labels: Dict[str, List[str]] = {}
    errors, gaze = [], []
    for stamp, old in reference.persons.items():
        new = run.persons.get(stamp, [])
        total += max(len(old), len(new))
        for i, j in match([corners(b) for b in old], [corners(b) for b in new]):
            matched += 1
            labels.setdefault(old[i].label, []).append(new[j].label)
            error = _distance(old[i].position, new[j].position)
            errors += [] if error is None else [error]
    for stamp, old in reference.faces.items():
        new = run.faces.get(stamp, [])
        gaze += [old[i].gaze == new[j].gaze
                 for i, j in match([corners(b) for b in old], [corners(b) for b in new])]
    azimuth_errors = []
    for stamp, azimuth, _ in reference.azimuths:
        nearest = min(run.azimuths, key=lambda a: abs(a[0] - stamp), default=None)
        if nearest is not None and abs(nearest[0] - stamp) < 0.25e9:
            azimuth_errors.append(angle_error(azimuth, nearest[1]))
    old_text = ' '.join(text for _, text in reference.transcripts)
    changes = [abs(run.counts.get(topic, 0) - count) / count
               for topic, count in reference.counts.items()
               if count and topic != '/diagnostics']
    return {'person_agreement': matched / max(total, 1), 'id_switches': _switches(labels),
            'position_error_m': _mean(errors), 'gaze_agreement': _mean([float(g) for g in gaze]),
            'wer': word_error_rate([old_text], [' '.join(t for _, t in run.transcripts)])
            if old_text.strip() else float('nan'),
            'azimuth_error_deg': _mean(azimuth_errors), 'count_change': max(changes, default=0.0)}


def verdicts(metrics: Dict[str, float], bounds: Dict[str, Tuple[float, str]]):
    """(name, value, bound, kind, passed) per metric; NaN (nothing to measure) passes."""
    rows = []
    for name, value in metrics.items():
        bound, kind = bounds[name]
        passed = math.isnan(value) or (value >= bound if kind == 'min' else value <= bound)
        rows.append((name, value, bound, kind, passed))
    return rows


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='compare', description=__doc__.split('\n\n')[0])
    parser.add_argument('run', type=Path, help='output bag of the run to score')
    against = parser.add_mutually_exclusive_group(required=True)
    against.add_argument('--truth', type=Path, help='<bag>.truth.json of the played bag')
    against.add_argument('--reference', type=Path, help='output bag of a previous run')
    parser.add_argument('--threshold', action='append', default=[], metavar='NAME=VALUE',
                        help='change a bound (repeatable)')
    parser.add_argument('--json', action='store_true', help='print one JSON line instead')
    args = parser.parse_args(argv)
    bounds = dict(TRUTH_BOUNDS if args.truth else RUN_BOUNDS)
    for setting in args.threshold:
        name, sep, value = setting.partition('=')
        if not sep or name not in bounds:
            parser.error(f"--threshold {setting}: expected NAME=VALUE, NAME one of "
                         f"{', '.join(bounds)}")
        bounds[name] = (float(value), bounds[name][1])
    args.bounds = bounds
    return args


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    run = read_outputs(args.run)
    metrics = (score_against_truth(run, json.loads(args.truth.read_text())) if args.truth
               else score_against_run(run, read_outputs(args.reference)))
    rows = verdicts(metrics, args.bounds)
    if args.json:
        print(json.dumps({name: {'value': value, 'bound': bound, 'kind': kind, 'pass': passed}
                          for name, value, bound, kind, passed in rows}))
    else:
        print(f'{"metric":<20}{"value":>10}  bound')
        for name, value, bound, kind, passed in rows:
            sign = '>=' if kind == 'min' else '<='
            print(f'{name:<20}{value:>10.3f}  {sign} {bound:g}  {"ok" if passed else "FAIL"}')
    return 0 if all(row[-1] for row in rows) else 1


if __name__ == '__main__':
    sys.exit(main())
