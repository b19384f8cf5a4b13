"""Faults while the vision nodes run as processes: the camera stalling and resuming, a flood
of corrupt frames, person_detection killed and restarted under a running face_detection.
Nothing may crash, and every problem must be named in the log.

Frames are published from here at about 10 fps (the still_people scene: three people, two
frontal faces) with the wall-clock stamp of each publication.
"""

import signal
import threading
import time

import cv2
import numpy as np
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, CompressedImage, Image

from conftest import log_text, wait_for
from dec_bags import rgbd_scene
from dec_bags.node_registry import NODES
from dec_bags.processes import default_params_file, executable_path
from dec_bags.replay import is_ready
from dec_common.image_codec import COMPRESSED_DEPTH_HEADER
from dec_interfaces.msg import FaceDetection, PersonDetection

PERIOD_S = 0.1


def _command(name, *ros_args):
    spec = NODES[name]
    return [executable_path(spec), '--ros-args', '--params-file', default_params_file(spec),
            *ros_args]


class CameraFeed:
    """Publishes the scene's colour, depth and camera info, or corrupt JPEGs, on a thread."""

    def __init__(self, node, compressed=False):
        frame = next(rgbd_scene.render(rgbd_scene.still_people()))
        self._node = node
        intrinsics = rgbd_scene.Intrinsics()
        self._info = CameraInfo(width=640, height=480,
                                k=[v for row in intrinsics.K for v in row])
        depth_mm = frame.depth.astype(np.uint16)
        color_topic = '/camera/color/image_raw'
        depth_topic = '/camera/aligned_depth_to_color/image_raw'
        if compressed:
            self._color = CompressedImage(format='rgb8; jpeg compressed bgr8')
            self._color.data = cv2.imencode('.jpg', frame.rgb[:, :, ::-1])[1].tobytes()
            self._depth = CompressedImage(format='16UC1; compressedDepth png')
            self._depth.data = COMPRESSED_DEPTH_HEADER.pack(0, 0.0, 0.0) + \
                cv2.imencode('.png', depth_mm)[1].tobytes()
            color_topic += '/compressed'
            depth_topic += '/compressedDepth'
        else:
            self._color = Image(encoding='rgb8', height=480, width=640, step=1920)
            self._color.data = frame.rgb.tobytes()
            self._depth = Image(encoding='16UC1', height=480, width=640, step=1280)
            self._depth.data = depth_mm.tobytes()
        self.color_pub = node.create_publisher(type(self._color), color_topic,
                                               qos_profile_sensor_data)
        self._depth_pub = node.create_publisher(type(self._depth), depth_topic,
                                                qos_profile_sensor_data)
        self._info_pub = node.create_publisher(CameraInfo, '/camera/color/camera_info', 10)
        self.corrupt = False
        self.paused = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        good = bytes(self._color.data)
        while not self._stop.wait(PERIOD_S):
            if self.paused.is_set():
                continue
            stamp = self._node.get_clock().now().to_msg()
            for msg in (self._info, self._depth, self._color):
                msg.header.stamp = stamp
                msg.header.frame_id = 'camera_color_optical_frame'
            self._color.data = b'\xff\xd8 not a jpeg' * 10 if self.corrupt else good
            self._info_pub.publish(self._info)
            self._depth_pub.publish(self._depth)
            self.color_pub.publish(self._color)

    def close(self):
        self._stop.set()
        self._thread.join(5)


@pytest.fixture
def received(ros):
    """Messages arriving on the vision outputs, with their arrival time."""
    messages = {'person': [], 'face': []}
    ros.node.create_subscription(PersonDetection, '/personDetection/data',
                                 lambda m: messages['person'].append((time.monotonic(), m)), 50)
    ros.node.create_subscription(FaceDetection, '/faceDetection/data',
                                 lambda m: messages['face'].append((time.monotonic(), m)), 50)
    return messages


def _since(messages, moment):
    return [m for t, m in messages if t > moment]


def _start(process_runner, ros, name, *ros_args):
    process = process_runner(_command(name, *ros_args), name=name)
    wait_for(lambda: process.poll() is not None or is_ready(ros.node, NODES[name]), 60,
             what=f'{name} to be ready')
    assert process.poll() is None, log_text(process)
    return process


def test_camera_stall_is_reported_and_frames_resume(ros, process_runner, received):
    person = _start(process_runner, ros, 'person_detection', '-p', 'imageTimeout:=1.0')
    feed = CameraFeed(ros.node)
    try:
        wait_for(lambda: len(received['person']) >= 3, 30, what='answers before the stall')
        feed.paused.set()
        wait_for(lambda: 'no colour image on /camera/color/image_raw' in log_text(person), 10,
                 what='the image-timeout warning')
        feed.paused.clear()
        resumed = time.monotonic()
        wait_for(lambda: len(_since(received['person'], resumed)) >= 3, 30,
                 what='answers after the stall')
    finally:
        feed.close()
    assert person.poll() is None
    person.send_signal(signal.SIGINT)
    assert person.wait(timeout=15) == 0


def test_a_flood_of_corrupt_frames_is_named_once_per_period_and_survived(
        ros, process_runner, received):
    person = _start(process_runner, ros, 'person_detection', '-p', 'useCompressed:=true')
    feed = CameraFeed(ros.node, compressed=True)
    try:
        wait_for(lambda: received['person'], 30, what='answers to good frames')
        feed.corrupt = True
        wait_for(lambda: 'does not decode' in log_text(person), 10, what='the warning')
        wait_for(lambda: 'more like this' in log_text(person), 20,
                 what='the count of warnings held back')
        feed.corrupt = False
        recovered = time.monotonic()
        wait_for(lambda: len(_since(received['person'], recovered)) >= 3, 30,
                 what='answers after the flood')
    finally:
        feed.close()
    log = log_text(person)
    # the flood was ~10 frames a second, the warning at most one per 5 s
    assert log.count('does not decode') <= 6
    person.send_signal(signal.SIGINT)
    assert person.wait(timeout=15) == 0


def test_faces_keep_flowing_while_person_detection_is_down_and_ids_return(
        ros, process_runner, received):
    face = _start(process_runner, ros, 'face_detection')
    person = _start(process_runner, ros, 'person_detection')
    feed = CameraFeed(ros.node)
    try:
        def owned_faces(since):
            return [m for m in _since(received['face'], since)
                    if any(pid for pid in m.person_label_id)]
        wait_for(lambda: owned_faces(0), 60, what='faces tied to person tracks')
        person.kill()
        person.wait(timeout=10)
        killed = time.monotonic()
        # after objectDetectionTimeout the faces come with ids of their own
        wait_for(lambda: [m for m in _since(received['face'], killed + 1.5)
                          if m.face_label_id and not any(m.person_label_id)], 30,
                 what='faces without person tracks while person_detection is down')
        person = _start(process_runner, ros, 'person_detection')
        restarted = time.monotonic()
        wait_for(lambda: owned_faces(restarted), 60,
                 what='faces tied to the new person tracks')
    finally:
        feed.close()
    assert face.poll() is None, log_text(face)
    face.send_signal(signal.SIGINT)
    assert face.wait(timeout=15) == 0
