"""Stand-ins for the robot's drivers in tests: publishers that reproduce the topic graph of
realsense2_camera and naoqi_driver2 as each is started, the stack's way or the driver's README's
(dec_common.core.drivers), from the driver's source (realsense-ros 4.55.1+, naoqi_driver2
2.1.2; ../shared/research/drivers.md). Their content is the still_people scene and 'please
follow me' from the left, on a thread, stamped with the wall clock at publication (both
drivers stamp with their arrival time: base_realsense_node.cpp:960 for frames from the
host clock, audio.cpp:174 `Time::now()`).

Tests run each as a process of its own (`python -m dec_bags.driver_doubles realsense --layout
readme`), as the drivers run; a restarted driver is a new process (new participant, new
publishers) with `--stamps-back-s`, as a driver that was stopped and started again
(respawned) looks to a subscriber.
"""

import argparse
import array
import signal
import threading
import time
from typing import Dict, List

import cv2
import numpy as np
import rclpy
from naoqi_bridge_msgs.msg import AudioBuffer
from rclpy.qos import QoSProfile, qos_profile_sensor_data, qos_profile_system_default
from rclpy.time import Time
from sensor_msgs.msg import CameraInfo, Image

from dec_bags import audio_scene, rgbd_scene
from dec_common.core.depth_registration import DepthRegistration
from dec_common.core.depth_sampling import Intrinsics
from dec_common.core.drivers import DRIVER_LAYOUTS, README_TOPICS
from dec_common.core.image_codec import message_bytes

CAMERA_PERIOD_S = 0.1           # 10 fps: enough for tests, Pepper's own rate
# reliable, volatile, depth 10: rclcpp's create_publisher(topic, 10) (naoqi_driver2
# publishers/basic.hpp:72) and the RealSense's camera_info (profile_manager.cpp:299, DEFAULT)
RELIABLE_10 = QoSProfile(depth=10)


def _topic(layout: str, driver: str, stack_topic: str) -> str:
    return README_TOPICS[driver][stack_topic] if layout == 'readme' else stack_topic


def _image(array: np.ndarray, encoding: str, frame_id: str) -> Image:
    height, width = array.shape[:2]
    message = Image(encoding=encoding, height=height, width=width,
                    step=array.strides[0])
    message.header.frame_id = frame_id
    message.data = message_bytes(np.ascontiguousarray(array))
    return message


def _info(intrinsics: Intrinsics, width: int, height: int, frame_id: str) -> CameraInfo:
    info = CameraInfo(width=width, height=height,
                      k=[intrinsics.fx, 0.0, intrinsics.cx, 0.0, intrinsics.fy, intrinsics.cy,
                         0.0, 0.0, 1.0])
    info.header.frame_id = frame_id
    return info


class _Double:
    """A driver: its own DDS participant (an rclpy context and node), publishing on a thread
    at the driver's period."""

    def __init__(self, name: str, period_s: float):
        self._name = name
        self._period_s = period_s
        self._context = self._node = None
        self._publishers: Dict[str, object] = {}
        self._stamp_offset_ns = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _come_up(self) -> None:
        self._context = rclpy.Context()
        rclpy.init(context=self._context)
        self._node = rclpy.create_node(self._name, context=self._context)
        self._publishers = {key: self._node.create_publisher(message_type, topic, qos)
                            for key, (message_type, topic, qos) in self.topics().items()}

    def _go_down(self) -> None:
        self._node.destroy_node()
        self._context.shutdown()

    def start(self):
        self._come_up()
        self._thread.start()
        return self

    def now(self):
        # the driver's clock: the wall clock, set back after a restart
        return Time(nanoseconds=time.time_ns() - self._stamp_offset_ns).to_msg()

    def set_back(self, stamps_back_s: float) -> None:
        """Stamps this much behind the wall clock: a driver restarted on a clock of its own."""
        self._stamp_offset_ns = round(stamps_back_s * 1e9)

    def _run(self) -> None:
        # on a fixed schedule, as a device delivers: waits that overrun do not add up
        due = time.monotonic()
        while not self._stop.wait(max(0.0, due - time.monotonic())):
            with self._lock:
                self.publish_once()
            due = max(due + self._period_s, time.monotonic() - self._period_s)

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(5)
        with self._lock:
            self._go_down()

    def topics(self) -> Dict[str, tuple]:
        raise NotImplementedError

    def publish_once(self) -> None:
        raise NotImplementedError


class RealSenseDouble(_Double):
    """realsense2_camera: colour rgb8 and depth 16UC1 (mm) at 640x480 (base_realsense_node.cpp:
    207-208), aligned depth only with align_depth.enable (rs_launch.py:79 defaults it off),
    `~/depth/image_rect_raw` always; the stack's launch sets SENSOR_DATA on the images,
    rs_launch.py leaves SYSTEM_DEFAULT (constants.h:80); camera_info reliable."""

    def __init__(self, layout: str = 'stack', aligned: bool = True):
        super().__init__('camera', CAMERA_PERIOD_S)
        self._layout, self._aligned = layout, aligned
        frame = next(rgbd_scene.render(rgbd_scene.still_people()))
        intrinsics = rgbd_scene.Intrinsics()
        self._color = _image(frame.rgb, 'rgb8', 'camera_color_optical_frame')
        self._depth = _image(frame.depth, '16UC1', 'camera_color_optical_frame')
        self._unaligned = _image(frame.depth, '16UC1', 'camera_depth_optical_frame')
        self._info = _info(Intrinsics(intrinsics.fx, intrinsics.fy, intrinsics.cx,
                                      intrinsics.cy), 640, 480, 'camera_color_optical_frame')

    def topics(self):
        image_qos = qos_profile_sensor_data if self._layout == 'stack' \
            else qos_profile_system_default
        name = lambda topic: _topic(self._layout, 'realsense', topic)     # noqa: E731
        unaligned = ('/camera/camera' if self._layout == 'readme' else '/camera') \
            + '/depth/image_rect_raw'
        topics = {'color': (Image, name('/camera/color/image_raw'), image_qos),
                  'info': (CameraInfo, name('/camera/color/camera_info'), RELIABLE_10),
                  'unaligned': (Image, unaligned, image_qos)}
        if self._aligned:
            topics['depth'] = (Image, name('/camera/aligned_depth_to_color/image_raw'),
                               image_qos)
        return topics

    def publish_once(self):
        stamp = self.now()
        messages = {'color': self._color, 'info': self._info, 'unaligned': self._unaligned,
                    'depth': self._depth}
        for key in ('info', 'unaligned', 'depth', 'color'):
            if key in self._publishers:
                messages[key].header.stamp = stamp
                self._publishers[key].publish(messages[key])


# Pepper's depth camera on a robot with stereo depth: 640x360 (boot_config.json
# stereo_resolution 9, tools/alvisiondefinitions.h:54); the scene's vertical view, wider
PEPPER_STEREO = Intrinsics(461.25, 461.25, 319.5, 179.5)


class NaoqiDouble(_Double):
    """naoqi_driver2: `audio` (AudioBuffer, 48 kHz, 4 channels interleaved, channel_map
    [3,5,0,2] or [0,2,1,4] by the robot's micro version: src/event/audio.cpp:46-71, 175-182),
    and the front camera (rgb8 320x240, CameraTop_optical_frame) and depth camera (16UC1,
    320x240 with an Xtion, 640x360 with stereo, CameraDepth_optical_frame) at 10 fps
    (converters/camera.cpp:193-221, boot_config.json), published only while their raw topic
    has subscribers (naoqi_driver.cpp:259, publishers/camera.hpp:62); topics relative to the
    node's namespace, /naoqi_driver by the stack's launch and / by its own
    (naoqi_driver.cpp:747,774,878). Every publisher reliable, depth 10."""

    def __init__(self, layout: str = 'stack', channel_map=(3, 5, 0, 2),
                 buffer_samples: int = 4096, stereo: bool = False, camera: bool = True):
        super().__init__('naoqi_driver', buffer_samples / audio_scene.FS)
        self._layout, self._camera = layout, camera
        self._channel_map = list(channel_map)
        scenario = audio_scene.AudioScenario(
            4.0, [audio_scene.Utterance('please follow me', 0.5, 90.0)])
        audio, _truth = audio_scene.synthesize(scenario)
        pcm = np.clip(np.rint(audio * 32767.0), -32768, 32767).astype(np.int16)
        usable = pcm.shape[1] // buffer_samples * buffer_samples
        # frame-major, the rows already in ALAudioDevice's order (RL, RR, FL, FR) whichever
        # label the driver gives them
        self._buffers: List[array.array] = [
            array.array('h', pcm[:, k:k + buffer_samples].T.tobytes())
            for k in range(0, usable, buffer_samples)]
        self._next = 0
        self._next_frame_s = 0.0
        frame = next(rgbd_scene.render(rgbd_scene.still_people()))
        scene = rgbd_scene.Intrinsics()
        color = cv2.resize(frame.rgb, (320, 240), interpolation=cv2.INTER_AREA)
        half = Intrinsics(scene.fx / 2, scene.fy / 2, (scene.cx + 0.5) / 2 - 0.5,
                          (scene.cy + 0.5) / 2 - 0.5)
        if stereo:
            depth = DepthRegistration().onto_color(
                frame.depth, (640, 360), PEPPER_STEREO,
                Intrinsics(scene.fx, scene.fy, scene.cx, scene.cy))
            depth_intrinsics = PEPPER_STEREO
        else:
            depth = cv2.resize(frame.depth, (320, 240), interpolation=cv2.INTER_NEAREST)
            depth_intrinsics = half
        self._frames = {
            'color': (_info(half, 320, 240, 'CameraTop_optical_frame'),
                      _image(color, 'rgb8', 'CameraTop_optical_frame')),
            'depth': (_info(depth_intrinsics, depth.shape[1], depth.shape[0],
                            'CameraDepth_optical_frame'),
                      _image(depth, '16UC1', 'CameraDepth_optical_frame'))}

    def topics(self):
        name = lambda topic: _topic(self._layout, 'naoqi', topic)     # noqa: E731
        topics = {'audio': (AudioBuffer, name('/naoqi_driver/audio'), RELIABLE_10)}
        if self._camera:
            topics.update({
                'color': (Image, name('/naoqi_driver/camera/front/image_raw'), RELIABLE_10),
                'color_info': (CameraInfo, name('/naoqi_driver/camera/front/camera_info'),
                               RELIABLE_10),
                'depth': (Image, name('/naoqi_driver/camera/depth/image_raw'), RELIABLE_10),
                'depth_info': (CameraInfo, name('/naoqi_driver/camera/depth/camera_info'),
                               RELIABLE_10)})
        return topics

    def publish_once(self):
        stamp = self.now()
        message = AudioBuffer(frequency=audio_scene.FS, channel_map=self._channel_map)
        message.header.stamp = stamp
        message.data = self._buffers[self._next]
        self._next = (self._next + 1) % len(self._buffers)
        self._publishers['audio'].publish(message)
        now_s = time.monotonic()
        if not self._camera or now_s < self._next_frame_s:
            return
        self._next_frame_s = now_s + CAMERA_PERIOD_S
        for camera, (info, image) in self._frames.items():
            if not self._publishers[camera].get_subscription_count():
                continue       # the driver converts a camera only for its raw subscribers
            info.header.stamp = image.header.stamp = stamp
            self._publishers[f'{camera}_info'].publish(info)
            self._publishers[camera].publish(image)


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='python -m dec_bags.driver_doubles',
        description='One driver double as a process of its own, until SIGINT or SIGTERM.')
    parser.add_argument('driver', choices=('realsense', 'naoqi'))
    parser.add_argument('--layout', choices=DRIVER_LAYOUTS, default='stack')
    parser.add_argument('--unaligned', action='store_true',
                        help='realsense: no aligned depth (rs_launch.py defaults)')
    parser.add_argument('--channel-map', default='3,5,0,2', help='naoqi: the labels')
    parser.add_argument('--buffer-samples', type=int, default=4096, help='naoqi: per buffer')
    parser.add_argument('--stereo', action='store_true', help='naoqi: 640x360 stereo depth')
    parser.add_argument('--no-camera', action='store_true', help='naoqi: audio only')
    parser.add_argument('--stamps-back-s', type=float, default=0.0,
                        help='stamps this much behind the wall clock (a restarted driver)')
    return parser.parse_args(argv)


def main(argv=None) -> None:
    args = parse_args(argv)
    if args.driver == 'realsense':
        double = RealSenseDouble(args.layout, aligned=not args.unaligned)
    else:
        double = NaoqiDouble(args.layout, [int(c) for c in args.channel_map.split(',')],
                             args.buffer_samples, args.stereo, not args.no_camera)
    double.set_back(args.stamps_back_s)
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    double.start()
    print(f'{args.driver} double publishing', flush=True)
    stop.wait()
    double.close()


if __name__ == '__main__':
    main()
