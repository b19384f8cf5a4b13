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

    scripts/bench face --head-pose

measures head-pose accuracy instead, on real faces, for the current default and the previous
one (pitch offset -8.5 deg, no landmark fallback) in the same run: the mean signed angles on
LFW's 100 faces (nearly all frontal, so a reference for the bias), mirrored pairs of the
package photos (mirroring flips yaw and roll and keeps pitch), the face each reads no pose
for, and the package photos' faces re-rendered turned by known yaws
(dec_bags.face_media.turned_view). Prints one JSON line.
"""

import argparse
import json
import math
import os
import statistics
import threading
import time
from pathlib import Path

import cv2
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
from face_detection.core.face_crops import eye_line_angle_deg, square_crop
from face_detection.core.face_detector import load_face_detector
from face_detection.core.head_pose import HeadPose, axes_from_pose, is_mutual_gaze, pose_from_axes
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from launch_all.core.nodes import NODES

WORKSPACE = Path(__file__).resolve().parents[2]
MODELS = WORKSPACE / 'face_detection' / 'models'
# the previous default's pitch offset, re-applied to the mesh's frame for the baseline
PREVIOUS_PITCH_OFFSET_DEG = -8.5
TURNED_YAWS_DEG = (15, 30, 45, 60, 70, 80)
GAZE_ANGLE_DEG = 10.0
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


class HeadPoseReader:
    """Both defaults' readings of every face CenterFace finds in an image."""

    def __init__(self, config: dict):
        self.detector = load_face_detector(MODELS / config['faceDetectorModel'],
                                           config['sixdrepnetConfidence'])
        self.head_pose = load_head_pose_estimator(MODELS / config['headPoseModel'])
        rebase = [pitch_levelling(offset) for offset in (face_mesh_head_pose.PITCH_OFFSET_DEG,
                                                      PREVIOUS_PITCH_OFFSET_DEG)]
        self._to_previous = rebase[0].T @ rebase[1]

    def read(self, bgr):
        """[(box, current pose, previous pose, mesh or None)] for each face."""
        faces = self.detector.detect(bgr)
        readings = []
        for index in range(len(faces)):
            landmarks = faces.landmarks[index]
            crop = square_crop(bgr, faces.xyxy[index], face_mesh_head_pose.CROP_MARGIN,
                               face_mesh_head_pose.CROP_SIZE, eye_line_angle_deg(landmarks))
            mesh = self.head_pose.mesh_in_image(crop)
            mesh_pose = None if mesh is None else face_mesh_head_pose.pose_from_mesh(mesh)
            previous = HeadPose.unknown() if mesh_pose is None else pose_from_axes(
                axes_from_pose(mesh_pose) @ self._to_previous)
            readings.append((faces.xyxy[index], face_mesh_head_pose.combined_pose(
                mesh_pose, landmarks), previous, mesh))
        return readings


def pitch_levelling(pitch_offset_deg: float) -> np.ndarray:
    return cv2.Rodrigues(np.array([math.radians(pitch_offset_deg), 0.0, 0.0]))[0]


def _angles(pose: HeadPose):
    return [pose.yaw, pose.pitch, pose.roll]


def _signed_means(poses) -> dict:
    angles = np.array([_angles(pose) for pose in poses], float).reshape(-1, 3)
    known = angles[~np.isnan(angles[:, 0])]
    return {'faces': len(angles), 'unknown': int(len(angles) - len(known)),
            'mean_yaw_pitch_roll': [round(float(v), 1) for v in known.mean(0)],
            'median_yaw_pitch_roll': [round(float(v), 1) for v in np.median(known, 0)],
            'mutual_gaze': sum(is_mutual_gaze(pose, GAZE_ANGLE_DEG) for pose in poses)}


def head_pose_accuracy() -> dict:
    from dec_bags import face_media as media
    from dec_bags import real_people
    reader = HeadPoseReader(packaged_config())
    result = {'benchmark': 'face_head_pose', 'gaze_angle_deg': GAZE_ANGLE_DEG,
              'pitch_offset_deg': {'current': face_mesh_head_pose.PITCH_OFFSET_DEG,
                                   'previous': PREVIOUS_PITCH_OFFSET_DEG}}
    gaze_changes = []
    for upscale in (4, 2):
        readings = [reading for first in (0, 50)
                    for reading in reader.read(media.lfw_mosaic(True, first, upscale=upscale))]
        result[f'lfw_{25 * upscale}px'] = {
            which: _signed_means([reading[column] for reading in readings])
            for which, column in (('current', 1), ('previous', 2))}
        gaze_changes += [(f'lfw_{25 * upscale}px', reading[1], reading[2])
                         for reading in readings]
    photos = {'astronaut': media.astronaut(), 'grace_hopper': media.grace_hopper(),
              'cameraman': media.cameraman()}
    photos.update((photo.name, photo.load()) for photo in real_people.PHOTOS
                  if photo.name in ('t1', 'zidane', 'bus'))
    per_face, mirror_gaps = {}, {'current': [], 'previous': []}
    for name, bgr in photos.items():
        width = bgr.shape[1]
        mirrored = reader.read(media.mirrored(bgr))
        for index, (box, current, previous, _mesh) in enumerate(reader.read(bgr)):
            centre_x = width - (box[0] + box[2]) / 2
            twin = min(mirrored, key=lambda r: abs((r[0][0] + r[0][2]) / 2 - centre_x))
            per_face[f'{name}#{index}'] = {
                'current': [round(v, 1) for v in _angles(current)],
                'current_mirrored': [round(v, 1) for v in _angles(twin[1])],
                'previous': [round(v, 1) for v in _angles(previous)],
                'previous_mirrored': [round(v, 1) for v in _angles(twin[2])]}
            for which, pose, mirror in (('current', current, twin[1]),
                                        ('previous', previous, twin[2])):
                # mirroring flips yaw and roll and keeps pitch
                mirror_gaps[which].append([pose.yaw + mirror.yaw, pose.pitch - mirror.pitch,
                                           pose.roll + mirror.roll])
            gaze_changes += [(name, current, previous), (name + '_mirrored', twin[1], twin[2])]
    result['photo_faces'] = per_face
    result['mirror_gap_mean_abs_yaw_pitch_roll'] = {
        which: [round(float(v), 1) for v in np.nanmean(np.abs(np.array(gaps)), 0)]
        for which, gaps in mirror_gaps.items()}
    result['mutual_gaze_changed'] = [
        {'image': image, 'current': [round(v, 1) for v in _angles(current)],
         'previous': [round(v, 1) for v in _angles(previous)],
         'gaze_now': is_mutual_gaze(current, GAZE_ANGLE_DEG)}
        for image, current, previous in gaze_changes
        if is_mutual_gaze(current, GAZE_ANGLE_DEG) != is_mutual_gaze(previous, GAZE_ANGLE_DEG)]
    result['turned_views'] = turned_view_accuracy(reader, media, photos)
    return result


def turned_view_accuracy(reader: HeadPoseReader, media, photos) -> dict:
    """The photos' faces of 60 px or more, turned by known yaws both ways: per |yaw|, how many
    are found, have no pose, read the turn's sign, and the mean error of the yaw's change
    (reading on the turned view minus reading on the photo, against the turn)."""
    rows = {which: {yaw: [] for yaw in TURNED_YAWS_DEG} for which in ('current', 'previous')}
    found = {yaw: [0, 0] for yaw in TURNED_YAWS_DEG}
    for bgr in photos.values():
        for box, current, previous, mesh in reader.read(bgr):
            if mesh is None or box[2] - box[0] < 60:
                continue
            centre = (box[:2] + box[2:]) / 2
            for yaw in TURNED_YAWS_DEG:
                for signed in (yaw, -yaw):
                    view = reader.read(media.turned_view(bgr, mesh, signed))
                    near = [r for r in view if np.linalg.norm((r[0][:2] + r[0][2:]) / 2 - centre)
                            < 0.5 * (box[2] - box[0]) + 20]
                    found[yaw][1] += 1
                    if not near:
                        continue
                    found[yaw][0] += 1
                    for which, column, start in (('current', 1, current),
                                                 ('previous', 2, previous)):
                        rows[which][yaw].append((signed, near[0][column].yaw - start.yaw))
    summary = {}
    for yaw in TURNED_YAWS_DEG:
        entry = {'found': f'{found[yaw][0]}/{found[yaw][1]}'}
        for which in rows:
            pairs = np.array(rows[which][yaw], float).reshape(-1, 2)
            known = pairs[~np.isnan(pairs[:, 1])]
            entry[which] = {
                'unknown': int(len(pairs) - len(known)),
                'right_sign': int((np.sign(known[:, 1]) == np.sign(known[:, 0])).sum()),
                'mean_abs_error': round(float(np.abs(known[:, 1] - known[:, 0]).mean()), 1)
                if len(known) else None,
                'mean_read_turn': round(float(np.abs(known[:, 1]).mean()), 1)
                if len(known) else None}
        summary[f'yaw_{yaw}'] = entry
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--frames', type=int, default=60)
    parser.add_argument('--fps', type=float, default=10.0)
    parser.add_argument('--head-pose', action='store_true',
                        help='measure head-pose accuracy on real faces instead of the cost')
    args = parser.parse_args(argv)
    if args.head_pose:
        print(json.dumps(head_pose_accuracy()))
        return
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
