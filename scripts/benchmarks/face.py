"""Face detection cost: the node as a process on 640x480 RGB-D frames with 1 and with 4
faces, against the bare ONNX Runtime inference of its two models on the same frames.

    scripts/bench face [--frames 60] [--fps 10]

Each scene is a generator scene (photos as people, standing still), sent closed-loop: a
frame, its answer, then the next frame no sooner than 1/fps after the last, so that the
latency is one frame's work and never a queue's. Before each frame the bare inference runs
once here, so that both see the same load on a shared machine. The node runs with its
packaged configuration, requirePersonDetection false (its own cost only). Per scene:
  - `node_p50_ms`, `node_p95_ms`: receipt of the colour image to publication, as the node
    reports it on /diagnostics (a fresh node per scene);
  - `round_trip_p50_ms`, `round_trip_p95_ms`: publication of the colour image here to the
    answer's arrival here;
  - `bare_p50_ms`: session.run of CenterFace on its pre-processed input plus session.run of
    the face mesh on each face's crop (the packaged models), same thread setting;
  - `overhead_ratio`: node p50 / bare p50 (target <= 1.2); `paired_ratio_p50`: the median
    over frames of round trip / the bare run just before it, steadier when the load drifts;
  - `node_cpu_percent` (over the scene's wall time, bare runs included) and
    `node_cpu_ms_per_frame` (the node's CPU time per answered frame);
  - `frames_lost`: frames whose answer never came (lost on the way as best-effort images).
Prints one JSON line.

Head-pose accuracy on real labelled faces: scripts/bench headpose.
"""

import argparse
import json
import os
import statistics
import threading
import time
from pathlib import Path

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, Image

from dec_bags import rgbd_scene
from dec_bags.processes import default_params_file, start_node, stop_node
from dec_bags.ros_io import spun_node
from dec_common.core.image_codec import message_bytes
from dec_common.core.percentile import percentile
from dec_interfaces.msg import FaceDetection
from face_detection import topics as face_topics
from face_detection.core import face_mesh_head_pose
from face_detection.core.face_crops import square_crop
from face_detection.core.face_detector import load_face_detector
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from launch_all.core.nodes import NODES

WORKSPACE = Path(__file__).resolve().parents[2]
MODELS = WORKSPACE / 'face_detection' / 'models'
SPEC = NODES['face_detection']
# a frame without an answer by then was lost on the way (best-effort images) and is counted
ANSWER_TIMEOUT_S = 3.0
# the first frame may go before the node's side of discovery has seen this publisher
FIRST_FRAME_TRIES, FIRST_FRAME_WAIT_S = 10, 1.0
SCENES = {
    'one_face': [('astronaut', 320.0, 1.8)],
    'four_faces': [('grace_hopper', 85.0, 2.5), ('astronaut', 245.0, 2.5),
                   ('grace_hopper', 400.0, 2.5), ('astronaut', 560.0, 2.5)],
}


def packaged_config() -> dict:
    return yaml.safe_load(default_params_file(SPEC).read_text())['face_detection'][
        'ros__parameters']


def scene_frame(placements):
    actors = [rgbd_scene.Actor(f'{photo}{index}', photo, [(column, depth)])
              for index, (photo, column, depth) in enumerate(placements)]
    frame = next(rgbd_scene.render(rgbd_scene.RgbdScenario(actors)))
    return frame.rgb[:, :, ::-1].copy(), frame.depth


class BareInference:
    """The packaged models' session.run alone: CenterFace on its pre-processed input, then
    the face mesh once per face on its crop."""

    def __init__(self, bgr, config: dict):
        threads = config['inferenceThreads']
        self.detector = load_face_detector(MODELS / config['faceDetectorModel'],
                                           config['sixdrepnetConfidence'], threads)
        self.head_pose = load_head_pose_estimator(MODELS / config['headPoseModel'], threads)
        faces = self.detector.detect(bgr)
        self.faces = len(faces)
        tensor, _scale = self.detector.input_tensor(bgr)
        self._detector_feed = {self.detector.session.get_inputs()[0].name: tensor}
        mesh_input = self.head_pose.session.get_inputs()[0].name
        self._mesh_feeds = [
            {mesh_input: square_crop(bgr, box, face_mesh_head_pose.CROP_MARGIN,
                                     face_mesh_head_pose.CROP_SIZE).pixels[np.newaxis, :, :, ::-1]
             .astype(np.float32) / 255.0} for box in faces.xyxy]
        self.times_ms = []
        self.run()   # warm-up, not counted
        self.times_ms.clear()

    def run(self) -> None:
        started = time.perf_counter()
        self.detector.session.run(None, self._detector_feed)
        for feed in self._mesh_feeds:
            self.head_pose.session.run(None, feed)
        self.times_ms.append((time.perf_counter() - started) * 1000)


def cpu_seconds(pid):
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


class Driver:
    """Publishes frames to the node and collects its answers and health reports."""

    def __init__(self, node):
        self.node = node
        self.sent, self.round_trips, self.health = {}, [], {}
        self.models_on = None
        self.faces = 0   # in the last answer
        self._awaited = None
        self.awaited_round_trip = float('nan')
        self._messages = ()
        self.answered = threading.Event()
        node.create_subscription(FaceDetection, face_topics.DATA, self._on_answer, 10)
        node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 10)
        self.color = node.create_publisher(Image, '/camera/color/image_raw',
                                           qos_profile_sensor_data)
        self.depth = node.create_publisher(Image, '/camera/aligned_depth_to_color/image_raw',
                                           qos_profile_sensor_data)
        self.info = node.create_publisher(CameraInfo, '/camera/color/camera_info', 10)

    def _on_answer(self, msg):
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        sent = self.sent.pop(key, None)
        if sent is not None:
            self.round_trips.append(time.monotonic() - sent)
            self.faces = len(msg.face_label_id)
            if key == self._awaited:
                self.awaited_round_trip = self.round_trips[-1]
                self.answered.set()

    def _on_diagnostics(self, msg):
        for status in msg.status:
            if status.name == SPEC.name:
                self.health = {value.key: value.value for value in status.values}
                self.models_on = status.hardware_id   # the models and their provider

    def use_frame(self, bgr, depth) -> None:
        """The colour, depth and camera info messages that send() stamps and publishes."""
        color = Image(encoding='rgb8', height=480, width=640, step=1920)
        color.data = message_bytes(bgr[:, :, ::-1])
        depth_msg = Image(encoding='16UC1', height=480, width=640, step=1280)
        depth_msg.data = message_bytes(depth.astype(np.uint16))
        intrinsics = rgbd_scene.Intrinsics()
        info = CameraInfo(width=640, height=480, k=[value for row in intrinsics.K
                                                    for value in row])
        self._messages = (info, depth_msg, color)

    def send(self, timeout_s: float = ANSWER_TIMEOUT_S) -> bool:
        """Publish the frame, newly stamped, and wait for its answer; whether it came."""
        stamp = self.node.get_clock().now().to_msg()
        for msg in self._messages:
            msg.header.stamp = stamp
            msg.header.frame_id = 'camera_color_optical_frame'
        self._awaited = (stamp.sec, stamp.nanosec)
        self.answered.clear()
        self.sent[self._awaited] = time.monotonic()
        for publisher, msg in zip((self.info, self.depth, self.color), self._messages):
            publisher.publish(msg)
        return self.answered.wait(timeout_s)


def run_node_on(bgr, depth, bare: BareInference, frames: int, fps: float, params: Path,
                log_dir: Path) -> dict:
    """The node's latencies on `frames` copies of the frame, each frame preceded by one bare
    inference here, so that both see the same machine load."""
    with spun_node('face_benchmark') as node:
        driver = Driver(node)
        driver.use_frame(bgr, depth)
        return _measure_node(node, driver, bare, frames, fps,
                             start_node(SPEC, [default_params_file(SPEC), params], log_dir))


def _measure_node(node, driver, bare: BareInference, frames: int, fps: float,
                  process) -> dict:
    try:
        deadline = time.monotonic() + 60
        while min(driver.color.get_subscription_count(),
                  driver.depth.get_subscription_count()) == 0:
            if time.monotonic() > deadline or process.popen.poll() is not None:
                raise SystemExit(f'face_detection did not start; log {process.log_path}')
            time.sleep(0.05)
        # not counted: until discovery has settled both ways
        if not any(driver.send(FIRST_FRAME_WAIT_S)
                   for _ in range(FIRST_FRAME_TRIES)):
            raise SystemExit(f'face_detection never answered; log {process.log_path}')
        driver.round_trips.clear()
        period = 1.0 / fps
        cpu_start, wall_start = cpu_seconds(process.popen.pid), time.monotonic()
        node_cpu_s, lost, paired_ratios = 0.0, 0, []
        for index in range(frames):
            bare.run()
            cpu_before = cpu_seconds(process.popen.pid)
            if driver.send():
                node_cpu_s += cpu_seconds(process.popen.pid) - cpu_before
                paired_ratios.append(driver.awaited_round_trip * 1000 / bare.times_ms[-1])
            else:
                lost += 1
            time.sleep(max(0.0, wall_start + (index + 1) * period - time.monotonic()))
        elapsed = time.monotonic() - wall_start
        cpu = (cpu_seconds(process.popen.pid) - cpu_start) / elapsed * 100
        deadline = time.monotonic() + 3.0   # a /diagnostics report that has seen every frame
        while int(driver.health.get('published', 0)) <= frames - lost and \
                time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        stop_node(process)
    return {'node_p50_ms': float(driver.health['latency_p50_s']) * 1000,
            'node_p95_ms': float(driver.health['latency_p95_s']) * 1000,
            'round_trip_p50_ms': statistics.median(driver.round_trips) * 1000,
            'round_trip_p95_ms': percentile(driver.round_trips, 0.95) * 1000,
            'faces_answered': driver.faces, 'frames_lost': lost, 'node_cpu_percent': cpu,
            'node_models_on': driver.models_on,
            'paired_ratio_p50': statistics.median(paired_ratios),
            'node_cpu_ms_per_frame': node_cpu_s / max(frames - lost, 1) * 1000}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--frames', type=int, default=60)
    parser.add_argument('--fps', type=float, default=10.0)
    args = parser.parse_args(argv)
    log_dir = Path('/tmp/face_benchmark_logs')
    log_dir.mkdir(parents=True, exist_ok=True)
    params = log_dir / 'face_benchmark.yaml'
    params.write_text('face_detection:\n  ros__parameters:\n    requirePersonDetection: false\n')
    config = packaged_config()
    result = {'benchmark': 'face', 'frames_per_scene': args.frames, 'fps_max': args.fps,
              'cpu_count': os.cpu_count(), 'inference_threads': config['inferenceThreads']}
    for name, placements in SCENES.items():
        bgr, depth = scene_frame(placements)
        bare = BareInference(bgr, config)
        measured = run_node_on(bgr, depth, bare, args.frames, args.fps, params, log_dir)
        bare_ms = statistics.median(bare.times_ms)
        result[name] = {
            'node_models_on': measured['node_models_on'],
            'faces_found': bare.faces, 'faces_answered': measured['faces_answered'],
            'frames_lost': measured['frames_lost'],
            'node_p50_ms': round(measured['node_p50_ms'], 1),
            'node_p95_ms': round(measured['node_p95_ms'], 1),
            'round_trip_p50_ms': round(measured['round_trip_p50_ms'], 1),
            'round_trip_p95_ms': round(measured['round_trip_p95_ms'], 1),
            'bare_p50_ms': round(bare_ms, 1),
            'overhead_ratio': round(measured['node_p50_ms'] / bare_ms, 3),
            'paired_ratio_p50': round(measured['paired_ratio_p50'], 3),
            'node_cpu_percent': round(measured['node_cpu_percent'], 1),
            'node_cpu_ms_per_frame': round(measured['node_cpu_ms_per_frame'], 1),
        }
    print(json.dumps(result))


if __name__ == '__main__':
    main()
