"""The main job's results from a replay: the annotated debug view as a video, the
transcripts with timings, the azimuth against the truth as a plot, and a summary.

    python -m dec_bags.main_job_report --bag IN --run OUT_BAG --out DIR [--wall-s S]

Drawn from the recorded outputs over the bag's own colour images: person boxes with track
ids, face boxes (green: mutual gaze) tied to their person, the latest sound direction on a
dial (0 = ahead, 90 = left) and the latest transcript.
"""

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import cv2
import numpy as np
from rosbags.highlevel import AnyReader

from dec_bags.compare import score_against_truth
from dec_bags.generate import COLOR
from dec_bags.run_outputs import RunOutputs, read_outputs
from dec_bags.typestore import typestore
from dec_common.core.stamps import stamp_ns

PERSON_COLOUR = (255, 160, 0)     # BGR
GAZE_COLOUR = (0, 220, 0)
NO_GAZE_COLOUR = (0, 0, 255)
SOUND_COLOUR = (0, 200, 255)
FONT = cv2.FONT_HERSHEY_SIMPLEX
# a transcript stays on screen this long (s of bag time)
CAPTION_S = 2.5


def colour_frames(bag: Path):
    """(stamp ns, BGR image) of every colour frame in the input bag."""
    with AnyReader([bag], default_typestore=typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == COLOR]
        for connection, _, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, connection.msgtype)
            rgb = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width, 3)
            yield stamp_ns(msg.header.stamp), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)


def _label(image, text, x, y, colour):
    (width, height), _ = cv2.getTextSize(text, FONT, 0.5, 1)
    y = max(int(y), height + 4)
    cv2.rectangle(image, (int(x), y - height - 4), (int(x) + width + 4, y), colour, -1)
    cv2.putText(image, text, (int(x) + 2, y - 3), FONT, 0.5, (0, 0, 0), 1, cv2.LINE_AA)


def _dial(image, azimuth: Optional[float]):
    """A top view of the robot: forward is up, left is left."""
    centre, radius = (image.shape[1] - 60, image.shape[0] - 100), 45
    cv2.circle(image, centre, radius + 8, (40, 40, 40), -1, cv2.LINE_AA)
    cv2.circle(image, centre, radius, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(image, 'sound (top view)', (centre[0] - 50, centre[1] - radius - 14), FONT,
                0.4, (0, 0, 0), 1, cv2.LINE_AA)
    if azimuth is not None:
        tip = (int(centre[0] - radius * math.sin(math.radians(azimuth))),
               int(centre[1] - radius * math.cos(math.radians(azimuth))))
        cv2.arrowedLine(image, centre, tip, SOUND_COLOUR, 2, cv2.LINE_AA, tipLength=0.25)
        cv2.putText(image, f'{azimuth:+.0f} deg', (centre[0] - 24, centre[1] + radius - 6),
                    FONT, 0.4, SOUND_COLOUR, 1, cv2.LINE_AA)


def annotate(image, stamp: int, run: RunOutputs, start_ns: int, captions) -> np.ndarray:
    view = image.copy()
    for box in run.persons.get(stamp, []):
        cv2.rectangle(view, (int(box.x0), int(box.y0)), (int(box.x1), int(box.y1)),
                      PERSON_COLOUR, 2)
        _label(view, f'person {box.label}  {box.position[2]:.1f} m', box.x0, box.y0,
               PERSON_COLOUR)
    for face in run.faces.get(stamp, []):
        colour = GAZE_COLOUR if face.gaze else NO_GAZE_COLOUR
        cv2.rectangle(view, (int(face.x0), int(face.y0)), (int(face.x1), int(face.y1)),
                      colour, 2)
        _label(view, 'gaze' if face.gaze else 'no gaze', face.x0, face.y1 + 18, colour)
    heard = [a for a in run.azimuths if a[0] <= stamp and stamp - a[0] < 1.0e9]
    _dial(view, heard[-1][1] if heard else None)
    said = [text for t, text in captions if t <= stamp < t + CAPTION_S * 1e9]
    if said:
        cv2.rectangle(view, (0, view.shape[0] - 34), (view.shape[1], view.shape[0]),
                      (0, 0, 0), -1)
        cv2.putText(view, f'heard: "{said[-1]}"', (8, view.shape[0] - 11), FONT, 0.6,
                    (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(view, f't = {(stamp - start_ns) / 1e9:4.1f} s', (8, 20), FONT, 0.55,
                (255, 255, 255), 1, cv2.LINE_AA)
    return view


def transcript_timings(run: RunOutputs, truth: dict) -> List[dict]:
    """Each transcript, when it was published (bag time, from the frames answered by then)
    and the utterance it answers (the last one that began before)."""
    rows = []
    for log_ns, text in run.transcripts:
        stamp = run.bag_stamp_at(log_ns)
        bag_s = None if stamp is None else round((stamp - truth['start_ns']) / 1e9, 3)
        spoken = [s for s in truth['audio']['segments']
                  if bag_s is not None and s['start_s'] <= bag_s]
        rows.append({'text': text, 'published_bag_s': bag_s,
                     'utterance': spoken[-1] if spoken else None})
    return rows


def plot_azimuth(run: RunOutputs, truth: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    figure, axes = pyplot.subplots(figsize=(7, 3.2), dpi=100)
    for i, segment in enumerate(truth['audio']['segments']):
        axes.hlines(segment['azimuth_deg'], segment['start_s'], segment['end_s'], colors='k',
                    linewidth=4, alpha=0.35, label='truth (while speaking)' if i == 0 else None)
        axes.annotate(f'"{segment["text"]}"', (segment['start_s'], segment['azimuth_deg'] + 8),
                      fontsize=8)
    times = [(stamp - truth['start_ns']) / 1e9 for stamp, _, _ in run.azimuths]
    axes.plot(times, [a for _, a, _ in run.azimuths], 'o', color='tab:orange',
              label='speech_localization')
    axes.set(xlabel='bag time (s)', ylabel='azimuth (deg, 90 = left)', ylim=(-180, 180),
             xlim=(0, truth['duration_s']), yticks=range(-180, 181, 90))
    axes.grid(alpha=0.3)
    axes.legend(loc='lower right', fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    pyplot.close(figure)


def node_diagnostics(run: RunOutputs) -> Dict[str, Dict[str, str]]:
    """The last /diagnostics values of each node."""
    return {name: values for _, name, values in run.diagnostics}


def summarise(run: RunOutputs, truth: dict, wall_s: Optional[float]) -> dict:
    persons = [b for boxes in run.persons.values() for b in boxes]
    faces = [f for boxes in run.faces.values() for f in boxes]
    return {
        'frames_answered': {'person_detection': len(run.persons),
                            'face_detection': len(run.faces)},
        'person_detections': len(persons),
        'person_tracks': sorted({b.label for b in persons}, key=int),
        'faces': len(faces), 'faces_in_mutual_gaze': sum(f.gaze for f in faces),
        'transcripts': [text for _, text in run.transcripts],
        'truth_utterances': [s['text'] for s in truth['audio']['segments']],
        'azimuth_estimates': len(run.azimuths),
        'scores_against_truth': score_against_truth(run, truth),
        'node_diagnostics': node_diagnostics(run),
        'wall_time_s': wall_s,
    }


def write_report(bag: Path, run_bag: Path, out: Path, wall_s: Optional[float]) -> dict:
    truth = json.loads(bag.with_name(bag.name + '.truth.json').read_text())
    run = read_outputs(run_bag)
    video_path = out / 'debug_view.mp4'
    writer = None
    captions = [(run.bag_stamp_at(log_ns), text) for log_ns, text in run.transcripts
                if run.bag_stamp_at(log_ns) is not None]
    for index, (stamp, image) in enumerate(colour_frames(bag)):
        view = annotate(image, stamp, run, truth['start_ns'], captions)
        if writer is None:
            writer = cv2.VideoWriter(str(video_path), cv2.VideoWriter_fourcc(*'mp4v'),
                                     truth['video']['fps'], (view.shape[1], view.shape[0]))
        writer.write(view)
        if index == len(run.persons) * 2 // 3:
            cv2.imwrite(str(out / 'debug_view.png'), view)
    if writer is not None:
        writer.release()
    plot_azimuth(run, truth, out / 'azimuth.png')
    (out / 'transcripts.json').write_text(json.dumps(transcript_timings(run, truth), indent=1))
    summary = summarise(run, truth, wall_s)
    (out / 'summary.json').write_text(json.dumps(summary, indent=1))
    return summary


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='main_job_report', description=__doc__.split('\n\n')[0])
    parser.add_argument('--bag', required=True, type=Path)
    parser.add_argument('--run', required=True, type=Path)
    parser.add_argument('--out', required=True, type=Path)
    parser.add_argument('--wall-s', type=float)
    args = parser.parse_args(argv)
    summary = write_report(args.bag, args.run, args.out, args.wall_s)
    print(json.dumps({k: summary[k] for k in ('person_detections', 'person_tracks', 'faces',
                                              'faces_in_mutual_gaze', 'transcripts')}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
