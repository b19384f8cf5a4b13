"""Person detection cost: the node as a process on a 15 fps 640x480 RGB-D stream, against
the bare ONNX Runtime inference of the same model on the same frames, in the same run.

    scripts/bench person [--seconds 60] [--fps 15] [--inference-threads N]

Frames are the people_walk scene (three people), looped. Measured:
  - `node_latency_*`: receipt of the colour image to publication, as the node reports it on
    /diagnostics (its last 300 frames), waiting for the worker included;
  - `node_processing_p50_ms`: from the worker taking the frame up to publication (decoding,
    detection, tracking, depth, message);
  - `round_trip_*`: publication of the colour image here to arrival of the answer here;
  - `node_inference_p50_ms`: session.run inside the node, as it reports it;
  - `inference_p50_ms`: session.run alone on the same frames, pre-processed, before and
    after the node's run (both medians shown too), one run each camera period (`--fps`), as
    the node runs it: a model run once every 67 ms is slower than one run back to back
    (caches and idle cores go cold; 19-20 against 17-18 ms for NanoDet-m here);
  - `inference_back_to_back_p50_ms`: the same runs without a pause, the fastest it can be;
  - the ratio node processing p50 / inference p50 (target <= 1.15), and against the
    back-to-back inference; the output rate, the frames dropped (newest-frame policy), the
    node's CPU use (per cent of one core), and whether latency grew over the run (p95 of the
    last third against the first third).
Prints one JSON line.
"""

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, Image

from dec_bags import rgbd_scene
from dec_bags.processes import default_params_file, start_node, stop_node
from dec_bags.ros_io import spun_node
from dec_common.core.image_codec import message_bytes
from dec_common.core.percentile import percentile
from dec_interfaces.msg import PersonDetection
from launch_all.core.nodes import NODES
from diagnostic_msgs.msg import DiagnosticArray
from person_detection import topics as person_topics
from person_detection.core.detectors import load_detector

MODEL = (Path(__file__).resolve().parents[2] / 'person_detection' / 'models' /
         'person_detection_nanodet_m_384x512.onnx')


def scene_frames():
    scenario = rgbd_scene.people_walk()
    return [(frame.rgb[:, :, ::-1].copy(), frame.depth) for frame in rgbd_scene.render(scenario)]


def bare_inference_ms(frames, threads, period_s=0.0, passes=2):
    """session.run alone on every frame, `passes` times, one run per `period_s` (0: back to
    back): the times in ms."""
    detector = load_detector(MODEL, threads)
    detector.warm_up()
    tensors = [detector.prepare(bgr)[0] for bgr, _depth in frames]
    times = []
    for tensor in tensors * passes:
        started = time.perf_counter()
        detector.session.run(None, {detector.input_name: tensor})
        finished = time.perf_counter()
        times.append((finished - started) * 1000)
        time.sleep(max(0.0, started + period_s - finished))
    return times


def bare_inference(frames, threads, period_s):
    """Inference at the camera period and back to back: {name: times in ms}."""
    return {'at_rate': bare_inference_ms(frames, threads, period_s),
            'back_to_back': bare_inference_ms(frames, threads)}


def cpu_seconds(pid):
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def image_messages(frames):
    messages = []
    for bgr, depth in frames:
        color = Image(encoding='rgb8', height=480, width=640, step=1920)
        color.data = message_bytes(bgr[:, :, ::-1])
        depth_msg = Image(encoding='16UC1', height=480, width=640, step=1280)
        depth_msg.data = message_bytes(depth.astype(np.uint16))
        messages.append((color, depth_msg))
    return messages


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=60.0)
    parser.add_argument('--fps', type=float, default=15.0)
    parser.add_argument('--inference-threads', type=int, default=1,
                        help='ONNX Runtime threads for the node and the bare inference alike '
                             '(1: the packaged configuration; 0: its choice)')
    args = parser.parse_args(argv)
    frames = scene_frames()
    period = 1.0 / args.fps
    # before and after the node's run, so that a drift of the machine's speed shows
    inference_before = bare_inference(frames, args.inference_threads, period)

    with spun_node('person_benchmark') as node:
        sent, answered, reported = {}, [], {}

        def on_answer(msg):
            key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            if key in sent:
                answered.append((time.monotonic(), time.monotonic() - sent[key]))

        def on_diagnostics(msg):
            for status in msg.status:
                if status.name == 'person_detection':
                    reported.update({kv.key: kv.value for kv in status.values},
                                    models_on=status.hardware_id)
        node.create_subscription(PersonDetection, person_topics.DATA, on_answer, 100)
        node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
        color_pub = node.create_publisher(Image, '/camera/color/image_raw',
                                          qos_profile_sensor_data)
        depth_pub = node.create_publisher(Image, '/camera/aligned_depth_to_color/image_raw',
                                          qos_profile_sensor_data)
        info_pub = node.create_publisher(CameraInfo, '/camera/color/camera_info', 10)

        spec = NODES['person_detection']
        log_dir = Path('/tmp/person_benchmark_logs')
        process = start_node(spec, [default_params_file(spec)], log_dir,
                             ['-p', f'inferenceThreads:={args.inference_threads}'])
        try:
            deadline = time.monotonic() + 60
            while color_pub.get_subscription_count() == 0 or \
                    node.count_publishers(person_topics.DATA) == 0:
                if time.monotonic() > deadline or process.popen.poll() is not None:
                    raise SystemExit(f'person_detection did not start; log {process.log_path}')
                time.sleep(0.05)
            messages = image_messages(frames)
            info = CameraInfo(width=640, height=480,
                              k=rgbd_scene.Intrinsics().K[0] + rgbd_scene.Intrinsics().K[1] +
                              rgbd_scene.Intrinsics().K[2])
            count = int(args.seconds * args.fps)
            cpu_start, wall_start = cpu_seconds(process.popen.pid), time.monotonic()
            for index in range(count):
                color, depth = messages[index % len(messages)]
                stamp = node.get_clock().now().to_msg()
                for msg in (color, depth, info):
                    msg.header.stamp = stamp
                    msg.header.frame_id = 'camera_color_optical_frame'
                sent[(stamp.sec, stamp.nanosec)] = time.monotonic()
                info_pub.publish(info)
                depth_pub.publish(depth)
                color_pub.publish(color)
                time.sleep(max(0.0, wall_start + (index + 1) * period - time.monotonic()))
            time.sleep(1.5)   # the last answers and a /diagnostics report
            elapsed = time.monotonic() - wall_start
            cpu = (cpu_seconds(process.popen.pid) - cpu_start) / elapsed * 100
        finally:
            stop_node(process)

    inference_after = bare_inference(frames, args.inference_threads, period)
    inference_ms, back_to_back_ms = (
        statistics.median(inference_before[kind] + inference_after[kind])
        for kind in ('at_rate', 'back_to_back'))
    latencies = [latency for _, latency in answered]
    third = max(len(latencies) // 3, 1)
    node_p50 = float(reported.get('latency_p50_s', 'nan')) * 1000
    processing_p50 = float(reported.get('processing_p50_s', 'nan')) * 1000
    print(json.dumps({
        'benchmark': 'person', 'inference_threads': args.inference_threads,
        'node_model_on': reported.get('models_on'),   # the model and its execution provider
        'frames_sent': count, 'fps_in': args.fps,
        'frames_answered': len(answered), 'output_rate_hz': round(len(answered) / elapsed, 2),
        'dropped_by_node': int(reported.get('dropped', -1)),
        'node_latency_p50_ms': round(node_p50, 1),
        'node_latency_p95_ms': round(float(reported.get('latency_p95_s', 'nan')) * 1000, 1),
        'node_processing_p50_ms': round(processing_p50, 1),
        'node_inference_p50_ms': round(float(reported.get('inference_p50_s', 'nan')) * 1000, 1),
        'round_trip_p50_ms': round(statistics.median(latencies) * 1000, 1),
        'round_trip_p95_ms': round(percentile(latencies, 0.95) * 1000, 1),
        'inference_p50_ms': round(inference_ms, 1),
        'inference_p50_before_after_ms': [
            round(statistics.median(inference_before['at_rate']), 1),
            round(statistics.median(inference_after['at_rate']), 1)],
        'inference_back_to_back_p50_ms': round(back_to_back_ms, 1),
        'overhead_ratio': round(processing_p50 / inference_ms, 3),
        'overhead_ratio_to_back_to_back': round(processing_p50 / back_to_back_ms, 3),
        'p95_first_third_ms': round(percentile(latencies[:third], 0.95) * 1000, 1),
        'p95_last_third_ms': round(percentile(latencies[-third:], 0.95) * 1000, 1),
        'node_cpu_percent': round(cpu, 1),
    }))


if __name__ == '__main__':
    main()
