"""The vision stack at camera rate: person_detection and face_detection as processes on a
640x480 RGB-D stream sent in real time (open loop, as a camera sends it).

    scripts/bench vision_stack [--seconds 20] [--fps 15] [--params-file YAML ...]

The still_people scene (three people, two frontal faces), newly stamped at each frame, is
published at `fps` whatever the nodes do. Three phases in one run, so that each node alone is
the baseline of the two together on the same machine: person_detection alone, face_detection
alone (requirePersonDetection false), then both (face_detection using person_detection's
tracks, as launched on the robot). Each node has its packaged configuration, then the
`--params-file`s (node-name keys pick each node's part). Per phase and node:
  - `answered`: the share of sent frames answered (target >= 0.95 with both);
  - `latency_p50_ms`, `latency_p95_ms`: publication here to the answer's arrival here;
  - `cpu_percent`: the node's CPU over the phase (100 = one core).
Prints one JSON line.
"""

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from dec_bags.camera_feed import CameraFeed
from dec_bags.processes import default_params_file, start_node, stop_node
from dec_bags.ros_io import spun_node
from dec_common.core.percentile import percentile
from dec_interfaces.msg import FaceDetection, PersonDetection
from face_detection import topics as face_topics
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics

# answers still arriving after the last frame are waited for this long
DRAIN_S = 2.0
OUTPUTS = {'person_detection': (person_topics.DATA, PersonDetection),
           'face_detection': (face_topics.DATA, FaceDetection)}
PHASES = {'person_alone': ('person_detection',), 'face_alone': ('face_detection',),
          'both': ('person_detection', 'face_detection')}


def cpu_seconds(pid):
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def run_phase(node, feed, names, seconds, fps, log_dir, extra_params):
    arrivals = {name: {} for name in names}
    subscriptions = [
        node.create_subscription(
            msg_type, topic,
            lambda msg, name=name: arrivals[name].setdefault(
                (msg.header.stamp.sec, msg.header.stamp.nanosec), time.monotonic()), 100)
        for name in names for topic, msg_type in [OUTPUTS[name]]]
    face_params = log_dir / 'face_alone.yaml'
    face_params.write_text('face_detection:\n  ros__parameters:\n'
                           '    requirePersonDetection: false\n')
    processes = {}
    try:
        for name in names:
            params = [default_params_file(NODES[name]), *extra_params]
            if name == 'face_detection' and 'person_detection' not in names:
                params.append(face_params)
            processes[name] = start_node(NODES[name], params, log_dir)
        feed.wait_until_answered(lambda: all(arrivals[name] for name in names), processes)
        for name in names:
            arrivals[name].clear()
        cpu_start = {name: cpu_seconds(p.popen.pid) for name, p in processes.items()}
        started = time.monotonic()
        sent = feed.send_for(seconds, fps)
        elapsed = time.monotonic() - started
        cpu = {name: (cpu_seconds(p.popen.pid) - cpu_start[name]) / elapsed * 100
               for name, p in processes.items()}
        time.sleep(DRAIN_S)
    finally:
        for process in processes.values():
            stop_node(process)
        for subscription in subscriptions:
            node.destroy_subscription(subscription)
    result = {}
    for name in names:
        latencies = [arrivals[name][stamp] - sent_at for stamp, sent_at in sent.items()
                     if stamp in arrivals[name]]
        result[name] = {'answered': round(len(latencies) / len(sent), 3),
                        'latency_p50_ms': round(statistics.median(latencies) * 1000, 1)
                        if latencies else None,
                        'latency_p95_ms': round(percentile(latencies, 0.95) * 1000, 1),
                        'cpu_percent': round(cpu[name], 1)}
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=20.0)
    parser.add_argument('--fps', type=float, default=15.0)
    parser.add_argument('--params-file', action='append', type=Path, default=[])
    args = parser.parse_args(argv)
    log_dir = Path('/tmp/vision_stack_benchmark_logs')
    log_dir.mkdir(parents=True, exist_ok=True)
    result = {'benchmark': 'vision_stack', 'fps': args.fps, 'seconds': args.seconds,
              'cpu_count': os.cpu_count(), 'params_files': [str(p) for p in args.params_file]}
    with spun_node('vision_stack_benchmark') as node:
        feed = CameraFeed(node, start=False)
        for phase, names in PHASES.items():
            result[phase] = run_phase(node, feed, names, args.seconds, args.fps, log_dir,
                                      args.params_file)
    print(json.dumps(result))


if __name__ == '__main__':
    main()
