"""A camera published from a test or a benchmark: the still_people scene (three people, two
frontal faces) as colour, depth and camera info, stamped with the wall clock at each
publication; or corrupt JPEGs, no depth, or depth stamped apart from colour on demand.

Tests let it run on its thread at about 10 fps (`start()`); benchmarks send it open loop at a
camera's rate (`send_for`)."""

import threading
import time

import cv2
import numpy as np
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import CameraInfo, CompressedImage, Image

from dec_bags import rgbd_scene
from dec_common.core.image_codec import COMPRESSED_DEPTH_HEADER, message_bytes

PERIOD_S = 0.1


class CameraFeed:
    """Publishes the scene's colour, depth and camera info, or corrupt JPEGs, on a thread."""

    def __init__(self, node, compressed=False, with_depth=True, start=True):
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
            self._color.data = message_bytes(cv2.imencode('.jpg', frame.rgb[:, :, ::-1])[1])
            self._depth = CompressedImage(format='16UC1; compressedDepth png')
            self._depth.data = message_bytes(COMPRESSED_DEPTH_HEADER.pack(0, 0.0, 0.0)
                                             + cv2.imencode('.png', depth_mm)[1].tobytes())
            color_topic += '/compressed'
            depth_topic += '/compressedDepth'
        else:
            self._color = Image(encoding='rgb8', height=480, width=640, step=1920)
            self._color.data = message_bytes(frame.rgb)
            self._depth = Image(encoding='16UC1', height=480, width=640, step=1280)
            self._depth.data = message_bytes(depth_mm)
        self.color_pub = node.create_publisher(type(self._color), color_topic,
                                               qos_profile_sensor_data)
        self._depth_pub = node.create_publisher(type(self._depth), depth_topic,
                                                qos_profile_sensor_data) if with_depth else None
        self._info_pub = node.create_publisher(CameraInfo, '/camera/color/camera_info', 10)
        self.corrupt = False
        self.depth_offset_ns = 0      # added to the depth stamps
        self.paused = threading.Event()
        self.depth_paused = threading.Event()
        self._stop = threading.Event()
        self._good = self._color.data
        self._corrupt = message_bytes(b'\xff\xd8 not a jpeg' * 10)
        self._thread = threading.Thread(target=self._run, daemon=True)
        if start:
            self._thread.start()

    def _run(self):
        while not self._stop.wait(PERIOD_S):
            if not self.paused.is_set():
                self.publish_frame()

    def publish_frame(self):
        """Publish one frame stamped now; its stamp as (sec, nanosec)."""
        stamp = self._node.get_clock().now().to_msg()
        for msg in (self._info, self._depth, self._color):
            msg.header.stamp = stamp
            msg.header.frame_id = 'camera_color_optical_frame'
        self._depth.header.stamp = Time(nanoseconds=Time.from_msg(stamp).nanoseconds
                                        + self.depth_offset_ns).to_msg()
        self._color.data = self._corrupt if self.corrupt else self._good
        self._info_pub.publish(self._info)
        if self._depth_pub is not None and not self.depth_paused.is_set():
            self._depth_pub.publish(self._depth)
        self.color_pub.publish(self._color)
        return stamp.sec, stamp.nanosec

    def send_for(self, seconds, fps):
        """Frames at `fps` for `seconds`, whatever the receivers do: {stamp: time.monotonic()
        when sent}."""
        sent = {}
        started = time.monotonic()
        for index in range(int(seconds * fps)):
            time.sleep(max(0.0, started + index / fps - time.monotonic()))
            sent[self.publish_frame()] = time.monotonic()
        return sent

    def wait_until_answered(self, answered, processes, timeout_s=60.0, period_s=0.5):
        """Send a frame every `period_s` until `answered()` (discovery and model loading
        done); SystemExit naming the log of a node process that ended."""
        deadline = time.monotonic() + timeout_s
        while not answered():
            for process in processes.values():
                if process.popen.poll() is not None:
                    raise SystemExit(f'a node ended; its log: {process.log_path}')
            if time.monotonic() > deadline:
                raise SystemExit(f'no answers within {timeout_s:g} s')
            self.publish_frame()
            time.sleep(period_s)

    def close(self):
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(5)
