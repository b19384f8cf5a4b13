"""RGB-D camera input shared by the vision nodes: topics per camera, subscriptions with the
sensor-data QoS, approximate-time pairing, decoding and checks, and processing of the newest
pair on a worker thread so the executor thread only receives.

realsense and pepper select that camera's topics (the robot's topics file,
dec_common/data/pepper_topics.yaml, one copy for both vision nodes); any other value reads
the RealSense topic names, as recorded bags do.
"""

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Dict, Optional, Type

import numpy as np
import yaml
from ament_index_python.packages import get_package_share_directory
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from std_msgs.msg import Header

from dec_common.core import image_codec
from dec_common.core.depth_registration import SAME_PIXELS, DepthRegistration
from dec_common.core.depth_sampling import Intrinsics
from dec_common.core.latest_worker import LatestWorker
from dec_common.core.problem_log import ProblemLog
from dec_common.core.rgbd_pairing import DepthWatch, RgbdPairer
from dec_common.core.silent_inputs import WatchedInput
from dec_common.core.stamps import stamp_ns
from dec_common.core.startup_error import StartupError
from dec_common.input_watch import InputWatch, type_name

# The synchroniser slop of spec D4.2.1: Pepper's two cameras are not synchronised.
SLOP_S = {'realsense': 0.1, 'pepper': 5.0}
WARNING_PERIOD_S = 5.0
TOPICS_FILE = 'pepper_topics.yaml'


@dataclass(frozen=True)
class CameraTopics:
    color: str
    color_type: Type
    depth: str
    depth_type: Type
    color_info: str
    slop_s: float
    depth_info: Optional[str] = None    # a depth camera of its own (Pepper), else None


def camera_topics(camera: str, use_compressed: bool,
                  topics_file: Optional[Path] = None) -> CameraTopics:
    """The topics a node reads for `camera`, from the topics file (the installed one by
    default)."""
    if topics_file is None:
        topics_file = Path(get_package_share_directory('dec_common')) / 'data' / TOPICS_FILE
    topics: Dict[str, str] = yaml.safe_load(Path(topics_file).read_text())
    if camera == 'pepper':
        if use_compressed:
            raise StartupError(
                "parameter 'useCompressed' is true with camera pepper: not supported (spec "
                'Table 2). naoqi_driver converts and publishes a camera only while its raw '
                'topic has subscribers (its publishers/camera.hpp), so a compressed-only '
                'subscriber would get nothing; set useCompressed: false')
        return CameraTopics(topics['PepperFrontCamera'], Image, topics['PepperDepthCamera'],
                            Image, topics['PepperFrontCameraInfo'], SLOP_S['pepper'],
                            topics['PepperDepthCameraInfo'])
    return CameraTopics(
        topics['RealSenseCameraRGBCompressed' if use_compressed else 'RealSenseCameraRGB'],
        CompressedImage if use_compressed else Image,
        topics['RealSenseCameraDepthCompressed' if use_compressed else 'RealSenseCameraDepth'],
        CompressedImage if use_compressed else Image,
        topics['RealSenseCameraInfo'], SLOP_S['realsense'])


@dataclass(frozen=True)
class RgbdFrame:
    """One decoded colour + depth pair."""

    header: Header              # the colour image's
    color: np.ndarray           # BGR uint8 [H, W, 3]
    depth: np.ndarray           # float32 metres, 0 = no reading (all 0 without a depth
                                # stream); may differ in size (Pepper)
    intrinsics: Optional[Intrinsics]   # None until a valid colour CameraInfo arrived
    received: float             # time.monotonic() when the colour image arrived
    started: float              # time.monotonic() when the worker took the pair up


def _decode_color(msg) -> np.ndarray:
    if isinstance(msg, CompressedImage):
        return image_codec.decode_compressed_color(msg.format, msg.data)
    return image_codec.decode_color(msg.encoding, msg.height, msg.width, msg.step, msg.data)


def _decode_depth(msg) -> np.ndarray:
    if isinstance(msg, CompressedImage):
        return image_codec.decode_compressed_depth(msg.format, msg.data)
    return image_codec.decode_depth(msg.encoding, msg.height, msg.width, msg.step, msg.data,
                                    bool(msg.is_bigendian))


class RgbdInput:
    """Subscribes to one camera and calls `on_frame(RgbdFrame)` on a worker thread.

    Only the newest pair is processed: pairs that arrive while the worker is busy replace
    the waiting one and are counted as dropped (with `waiting_frames` above 1, that many
    wait and the oldest is dropped: for a node whose processing waits for another node's
    answer to the same frame). Problems with the input are logged as
    throttled warnings and the pair is skipped; the node keeps running. Without depth (the
    topic silent, or never published) colour frames are processed alone, with a depth of 0
    everywhere, after a warning naming the depth topic.
    """

    def __init__(self, node: Node, topics: CameraTopics, on_frame: Callable[[RgbdFrame], None],
                 image_timeout_s: float, waiting_frames: int = 1):
        self._node = node
        # the names as remapped: what is subscribed, asked of the graph and logged
        self.topics = topics = replace(topics, **{
            kind: node.resolve_topic_name(getattr(topics, kind))
            for kind in ('color', 'depth', 'color_info', 'depth_info')
            if getattr(topics, kind)})
        self._on_frame = on_frame
        self._problems = ProblemLog(node.get_logger(), WARNING_PERIOD_S)
        self._pairer = RgbdPairer(topics.slop_s)
        self._intrinsics: Optional[Intrinsics] = None
        self._depth_intrinsics: Optional[Intrinsics] = None
        self._registration = DepthRegistration()
        self._registration_said = None     # the sizes and method last logged
        self._depth_watch = DepthWatch(time.monotonic())
        self._last_stamps = {'color': None, 'depth': None}
        self.counts = {'color': 0, 'depth': 0, 'pairs': 0, 'color_only': 0, 'repeated': 0,
                       'bad': 0, 'failed': 0}
        self._counts_at_last_check = dict(self.counts)
        self._worker = LatestWorker(self._process, self._report_failure,
                                    name=f'{node.get_name()}-frames', capacity=waiting_frames)
        group = MutuallyExclusiveCallbackGroup()   # the pairer is used from one thread
        self._timer = node.create_timer(1.0, self._check_pairing, callback_group=group)
        inputs = ((CameraInfo, topics.color_info, self._on_info, 'camera info'),
                  *(((CameraInfo, topics.depth_info, self._on_depth_info, 'depth camera info'),)
                    if topics.depth_info else ()),
                  (topics.depth_type, topics.depth, self._on_depth, 'depth image'),
                  (topics.color_type, topics.color, self._on_color, 'colour image'))
        # silent inputs named on the console with what the graph carries instead
        self._silence = InputWatch(node, [
            WatchedInput(what, topic, type_name(message_type))
            for message_type, topic, _, what in inputs], image_timeout_s, group)
        self._subscriptions = [node.create_subscription(
            message_type, topic, self._silence.heard(topic, callback), qos_profile_sensor_data,
            callback_group=group) for message_type, topic, callback, _ in inputs]

    @property
    def dropped(self) -> int:
        """Pairs never processed: replaced while waiting, or never matched with depth."""
        return self._worker.dropped + self._pairer.unpaired_colors

    def _on_info(self, msg: CameraInfo) -> None:
        self._intrinsics = Intrinsics.from_k(msg.k)

    def _on_depth_info(self, msg: CameraInfo) -> None:
        self._depth_intrinsics = Intrinsics.from_k(msg.k)

    def _on_color(self, msg) -> None:
        now = time.monotonic()
        self.counts['color'] += 1
        stamp = stamp_ns(msg.header.stamp)
        if stamp == self._last_stamps['color']:
            # a camera repeating a frame, or a player sending its first frame again: one
            # answer per frame, and the copy must not take the next frame's depth
            self.counts['repeated'] += 1
            return
        self._last_stamps['color'] = stamp
        self._depth_watch.color_arrived()
        if self._depth_watch.absent(
                now, lambda: self._node.count_publishers(self.topics.depth)):
            self.counts['color_only'] += 1
            silent_s = self._depth_watch.silent_for(now)
            # at start-up a topic nobody publishes is known at once, before a second passes
            since = f'for {silent_s:.0f} s' if silent_s >= 1.0 else '(no publisher)'
            self._problems.warn(
                f'no depth image on {self.topics.depth} {since}: colour frames are processed '
                'without depth (depth 0, positions NaN)')
            self._worker.submit(((msg, now), None))
            return
        self._submit(self._pairer.add_color(stamp, (msg, now)))

    def _on_depth(self, msg) -> None:
        self.counts['depth'] += 1
        stamp = self._last_stamps['depth'] = stamp_ns(msg.header.stamp)
        self._depth_watch.depth_arrived(time.monotonic())
        self._submit(self._pairer.add_depth(stamp, msg))

    def _submit(self, pair) -> None:
        if pair is not None:
            self.counts['pairs'] += 1
            self._worker.submit(pair)

    def _process(self, pair) -> None:
        (color_msg, received), depth_msg = pair
        started = time.monotonic()
        try:
            color = _decode_color(color_msg)
            if depth_msg is None:
                depth = np.zeros(color.shape[:2], np.float32)
            else:
                depth = self._onto_color(_decode_depth(depth_msg), color)
        except image_codec.ImageFormatError as error:
            self.counts['bad'] += 1
            self._problems.warn(str(error))
            return
        self._on_frame(RgbdFrame(color_msg.header, color, depth, self._intrinsics,
                                 received, started))

    def _onto_color(self, depth: np.ndarray, color: np.ndarray) -> np.ndarray:
        """Depth of another size resampled onto the colour pixels (core/depth_registration);
        how, said once per sizes and method."""
        size = (color.shape[1], color.shape[0])
        registered = self._registration.onto_color(depth, size, self._intrinsics,
                                                   self._depth_intrinsics)
        said = (depth.shape, size, self._registration.method)
        if self._registration.method != SAME_PIXELS and said != self._registration_said:
            self._registration_said = said
            self._node.get_logger().info(
                f'depth {depth.shape[1]}x{depth.shape[0]} mapped onto colour '
                f'{size[0]}x{size[1]}: {self._registration.method}')
        return registered

    def _report_failure(self, error: Exception) -> None:
        self.counts['failed'] += 1
        self._problems.failure(error, 'processing a frame')

    def _check_pairing(self) -> None:
        """Both streams arrived since the last check but nothing paired: their stamps are
        further apart than the slop (another clock, or a driver that stamps late)."""
        last, self._counts_at_last_check = self._counts_at_last_check, dict(self.counts)
        arrived = {kind: self.counts[kind] > last[kind] for kind in ('color', 'depth', 'pairs')}
        if not arrived['color'] or not arrived['depth'] or arrived['pairs']:
            return
        apart_s = abs(self._last_stamps['color'] - self._last_stamps['depth']) / 1e9
        self._problems.warn(
            f'colour ({self.topics.color}) and depth ({self.topics.depth}) images arrive '
            f'but none pair: the newest are {apart_s:.3f} s apart, more than the slop of '
            f'{self.topics.slop_s:g} s')

    def close(self) -> None:
        """Unsubscribe and stop the worker (after the frame in progress)."""
        for subscription in self._subscriptions:
            self._node.destroy_subscription(subscription)
        self._node.destroy_timer(self._timer)
        self._silence.close()
        self._worker.stop()
