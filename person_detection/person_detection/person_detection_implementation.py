"""The person_detection node: detect, track and localise objects in RGB-D frames.

Wiring only; the work is in detectors, tracking, localization and debug_view. Frames are
processed on the camera input's worker thread (newest pair only), so receiving never waits.
The detector runs on one frame in detectionInterval; the tracker predicts the others.
"""

import time
from collections import deque

from geometry_msgs.msg import Point
from sensor_msgs.msg import Image

from dec_common.camera_input import RgbdFrame, RgbdInput, camera_topics
from dec_common.core import image_codec
from dec_common.core.camera_parameters import camera_frame_rate
from dec_common.core.models import resolve_model
from dec_common.core.onnx_sessions import DeviceError, ModelLoadError, used_providers
from dec_common.core.startup_error import StartupError
from dec_common.detections_qos import DETECTIONS_QOS
from dec_common.diagnostics import OK, WARN, percentiles
from dec_common.managed_node import ACTIVE, ManagedNode
from dec_interfaces.msg import PersonDetection
from person_detection import topics
from person_detection.core import debug_view
from person_detection.core.detectors import class_ids_for, kept_by, load_detector
from person_detection.core.localization import locate
from person_detection.core.tracking import PersonTracker
from person_detection.person_detection_parameters import PARAMETERS

PACKAGE = 'person_detection'
HOW_TO_GET_MODEL = ('the embedded default is provisioned by scripts/setup.sh (or '
                    '.venv/bin/python scripts/models/provision.py --only '
                    'person_detection_nanodet_m_384x512); the deliverable '
                    'person_detection_yolov11m.onnx is the robot\'s model, see the README '
                    '"Models" section')
# /diagnostics warns when a frame takes longer than a camera period at 15 fps
SLOW_FRAME_S = 1.0 / 15


class PersonDetectionNode(ManagedNode):

    def __init__(self, **kwargs):
        super().__init__(PACKAGE, **kwargs)

    def configure(self) -> None:
        self.config = self.read_parameters(PARAMETERS, self._apply_parameters)
        model_path = resolve_model(PACKAGE, self.config.modelFile, 'modelFile', HOW_TO_GET_MODEL)
        try:
            self._detector = load_detector(model_path, self.config.inferenceThreads,
                                           self.config.inferenceDevice,
                                           self.config.allowDeviceFallback)
        except DeviceError as error:   # names its own parameter
            raise StartupError(str(error)) from None
        except ModelLoadError as error:
            raise StartupError(f"parameter 'modelFile': {error}; {HOW_TO_GET_MODEL}") from None
        self.release_on_cleanup(delattr, self, '_detector')
        provider, device_warning = used_providers(self.config.inferenceDevice,
                                                  (self._detector.session,))
        if device_warning:
            self.get_logger().warning(device_warning)
        try:
            self._class_filter = class_ids_for(self._detector.class_names,
                                               self.config.targetClasses)
        except ValueError as error:
            raise StartupError(f"parameter 'targetClasses': {error}") from None
        self._detector.warm_up()
        self._latencies = deque(maxlen=300)   # receipt -> publish, seconds
        self._processing = deque(maxlen=300)  # decoding -> publish, seconds
        self._inference = deque(maxlen=300)   # session.run alone, seconds (detected frames)
        self._published = 0
        self._detected = 0                    # frames the detector ran on
        self.diagnostics.hardware_id = f'{model_path.name} on {provider}'
        self._camera = camera_topics(self.config.camera, self.config.useCompressed)
        self._summary = (f'{model_path.name} on {provider}, classes '
                         f'{self.config.targetClasses}')
        self.get_logger().info(f'configured: {self._summary}')

    def activate(self) -> None:
        # tracks start afresh: who was there before a pause is not matched to who is now
        self._tracker = PersonTracker(self.config.trackThreshold, self.config.trackBuffer,
                                      self.config.matchThreshold,
                                      camera_frame_rate(self.config.camera, self.config.frameRate),
                                      self.config.trackConfirmationFrames)
        self._frames_since_activation = 0     # the first one is detected
        self._publisher = self.create_active_publisher(PersonDetection, topics.DATA,
                                                       DETECTIONS_QOS)
        self._debug_publishers = None
        self.release_on_deactivate(setattr, self, '_debug_publishers', None)
        if self.config.verboseMode:
            self._create_debug_publishers()
        # the camera last: a subscribed node is a ready node
        self._input = RgbdInput(self, self._camera, self._process, self.config.imageTimeout)
        self.release_on_deactivate(self._input.close)
        self.log_ready(
            f'{self._summary}, colour {self._input.topics.color}, '
            f'depth {self._input.topics.depth}')

    def _apply_parameters(self, config, changes) -> None:
        if 'targetClasses' in changes:
            try:
                self._class_filter = class_ids_for(self._detector.class_names,
                                                   config.targetClasses)
            except ValueError as error:
                raise ValueError(f"parameter 'targetClasses': {error}") from None
        if config.verboseMode and self.lifecycle_state == ACTIVE and \
                self._debug_publishers is None:
            self._create_debug_publishers()

    def _create_debug_publishers(self) -> None:
        self._debug_publishers = (self.create_active_publisher(Image, topics.DEBUG, 1),
                                  self.create_active_publisher(Image, topics.DEPTH_DEBUG, 1))

    def _process(self, frame: RgbdFrame) -> None:
        height, width = frame.color.shape[:2]
        if self._frames_since_activation % self.config.detectionInterval == 0:
            detections = self._detector.detect(frame.color, self.config.confidenceThreshold,
                                               self._class_filter, self.config.nmsThreshold)
            tracked = self._tracker.update(detections)
            self._inference.append(self._detector.last_inference_s)
            self._detected += 1
        else:
            # a live change of confidenceThreshold or targetClasses holds on the next frame,
            # predicted or not
            tracked = kept_by(self._tracker.predict((width, height)),
                              self.config.confidenceThreshold, self._class_filter)
        objects = locate(tracked, self._detector.class_names, frame.depth, (width, height),
                         frame.intrinsics)
        self._publisher.publish(_message(frame, objects))
        published = time.monotonic()
        self._latencies.append(published - frame.received)
        self._processing.append(published - frame.started)
        self._published += 1
        self._frames_since_activation += 1
        if self.config.verboseMode:
            self._publish_debug(frame, objects)
            self.get_logger().info(
                f'{len(objects)} tracked: ' + ', '.join(
                    f'#{o.track_id} {o.class_name} z={o.centroid[2]:.2f}' for o in objects))

    def _publish_debug(self, frame: RgbdFrame, objects) -> None:
        debug, depth_debug = self._debug_publishers
        for publisher, image in ((debug, debug_view.annotate(frame.color, objects)),
                                 (depth_debug, debug_view.colourise_depth(frame.depth))):
            msg = Image(header=frame.header)
            msg.encoding, msg.height, msg.width, msg.step, data = image_codec.bgr8_payload(image)
            msg.data = data
            publisher.publish(msg)

    def health(self):
        p50, p95 = percentiles(self._latencies)
        processing_p50, _ = percentiles(self._processing)
        inference_p50, _ = percentiles(self._inference)
        values = dict(self._input.counts, published=self._published,
                      detected=self._detected, dropped=self._input.dropped, latency_p50_s=p50, latency_p95_s=p95,
                      processing_p50_s=processing_p50, inference_p50_s=inference_p50)
        if p50 > SLOW_FRAME_S:
            return WARN, f'slow: median frame latency {p50 * 1000:.0f} ms', values
        return OK, 'ok', values


def _point(xyz) -> Point:
    return Point(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def _message(frame: RgbdFrame, objects) -> PersonDetection:
    msg = PersonDetection(header=frame.header)
    msg.person_label_id = [o.track_id for o in objects]
    msg.class_names = [o.class_name for o in objects]
    msg.class_ids = [o.class_id for o in objects]
    msg.confidences = [o.confidence for o in objects]
    msg.centroids = [_point(o.centroid) for o in objects]
    msg.width = [float(o.width) for o in objects]
    msg.height = [float(o.height) for o in objects]
    msg.positions = [_point(o.position) for o in objects]
    return msg

