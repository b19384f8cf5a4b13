"""Speaker matching on the generated two-speaker scenes: utterances tied to the right person.

    scripts/bench speakers [--seeds 3] [--scenario two_speakers ...]

Each scenario (two people standing still, four turns said from where each stands and one by
someone out of view behind the robot, RT60 0.3 s, Pepper's fan noise at 10 dB SNR,
naoqi_driver's stamps; `two_speakers_no_depth` without valid depth, so that the people's
directions come from their image bearings) is written with each seed (a different noise draw and stamp jitter)
and replayed lock-step through person_detection, speech_recognition (continuous),
speech_localization and speaker_matching as processes. Every /speech_event/speaker answer is
judged against the truth: `correct` when its person track stands where the truth's speaker
stood, or it is nobody's for the turn out of view; `wrong` when it names another person (or
one for the turn out of view); `unmatched` when it names nobody for a person's turn;
`missed` are turns with no answer. Baseline in the same run, on the same person tracks: the
person nearest the image centre (whoever faces the robot most squarely is taken as the
speaker; it always names someone).

Prints one JSON line: per scenario the counts, the accuracy (correct / turns), the
baseline's, and the sound's azimuth error against the truth (mean absolute, degrees).
"""

import argparse
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from dec_bags.dds_isolation import private_domain
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.processes import default_params_file
from dec_bags.speaker_truth import actor_of_track, truth_segment
from dec_bags.typestore import typestore
from dec_bags.workspace import WORKSPACE
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics
from speech_event import topics as speech_topics

NODES_RUN = ('person_detection', 'speech_recognition', 'speech_localization',
             'speaker_matching')
SCENES = ('two_speakers', 'two_speakers_close', 'two_speakers_no_depth')


def replayed(bag: Path, out: Path, continuous: Path) -> dict:
    """{topic: [message, ...]} of the nodes' outputs for `bag`."""
    params = []
    for path in dict.fromkeys(default_params_file(NODES[name]) for name in NODES_RUN):
        params += ['--params-file', str(path)]
    result = subprocess.run(
        [str(WORKSPACE / 'scripts' / 'replay'), '--bag', str(bag), '--out', str(out),
         '--nodes', ','.join(NODES_RUN), '--lockstep', *params,
         '--params-file', str(continuous), '--settle', '6'],
        capture_output=True, text=True, timeout=600, env=dict(os.environ, **private_domain()))
    if result.returncode:
        raise RuntimeError(result.stdout + result.stderr)
    messages = {}
    with AnyReader([out], default_typestore=typestore()) as reader:
        wanted = [c for c in reader.connections
                  if c.topic in (speech_topics.SPEAKER, person_topics.DATA)]
        for connection, _, raw in reader.messages(connections=wanted):
            messages.setdefault(connection.topic, []).append(
                reader.deserialize(raw, connection.msgtype))
    return messages


def centre_track(person_messages, start, end, truth) -> str:
    """The baseline: the track nearest the image centre in the person message nearest the
    utterance's middle."""
    centre = truth['video']['intrinsics']['cx']
    middle = (start + end) / 2
    message = min((m for m in person_messages if m.person_label_id),
                  key=lambda m: abs(m.header.stamp.sec + m.header.stamp.nanosec / 1e9 - middle))
    distances = [abs(c.x - centre) for c in message.centroids]
    return message.person_label_id[int(np.argmin(distances))]


def judge(messages: dict, truth: dict):
    """The counts of one replay, and its sound azimuth errors (degrees)."""
    persons = messages.get(person_topics.DATA, [])
    counts = dict(correct=0, wrong=0, unmatched=0, missed=0, baseline_correct=0)
    errors, answered = [], set()
    for answer in messages.get(speech_topics.SPEAKER, []):
        segment = truth_segment(answer.start, answer.end, truth)
        answered.add(segment['start_s'])
        if np.isfinite(answer.azimuth):
            errors.append(abs((answer.azimuth - segment['azimuth_deg'] + 180.0) % 360.0 - 180.0))
        said_by = actor_of_track(answer.person_label_id, persons, truth) \
            if answer.person_label_id else ''
        if said_by == segment['speaker']:
            counts['correct'] += 1
        elif said_by:
            counts['wrong'] += 1
        else:
            counts['unmatched'] += 1
        start = answer.start.sec + answer.start.nanosec / 1e9
        end = answer.end.sec + answer.end.nanosec / 1e9
        baseline = centre_track(persons, start, end, truth)
        counts['baseline_correct'] += actor_of_track(baseline, persons, truth) == \
            segment['speaker']
    counts['missed'] = len(truth['audio']['segments']) - len(answered)
    return counts, errors


def main() -> None:
    parser = argparse.ArgumentParser(prog='bench speakers', description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', type=int, default=3)
    parser.add_argument('--scenario', action='append', choices=SCENES)
    args = parser.parse_args()
    started = time.monotonic()
    report = {'benchmark': 'speakers', 'load_1min': round(os.getloadavg()[0], 2),
              'seeds': args.seeds, 'scenarios': {}}
    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(temporary)
        continuous = folder / 'continuous.yaml'
        continuous.write_text('speech_recognition:\n  ros__parameters:\n'
                              '    action_server: false\n')
        for name in args.scenario or SCENES:
            totals = dict(turns=0, correct=0, wrong=0, unmatched=0, missed=0,
                          baseline_correct=0)
            errors = []
            for seed in range(args.seeds):
                bag = write_bag(SCENARIOS[name](), folder / f'seed{seed}', seed)
                truth = json.loads(bag.with_name(bag.name + '.truth.json').read_text())
                counts, seed_errors = judge(replayed(bag, folder / f'out_{name}_{seed}',
                                                     continuous), truth)
                totals['turns'] += len(truth['audio']['segments'])
                for key, value in counts.items():
                    totals[key] += value
                errors += seed_errors
            report['scenarios'][name] = dict(
                totals, accuracy=round(totals['correct'] / totals['turns'], 3),
                baseline_accuracy=round(totals['baseline_correct'] / totals['turns'], 3),
                sound_azimuth_mae_deg=round(float(np.mean(errors)), 2) if errors else None)
    report['load_1min_after'] = round(os.getloadavg()[0], 2)
    report['wall_s'] = round(time.monotonic() - started, 1)
    print(json.dumps(report))


if __name__ == '__main__':
    main()
