"""The face_detection node: faces, head pose and mutual gaze in RGB-D frames, each face tied
to its person track from /personDetection/data.

Wiring only; the work is in face_pipeline and the modules it uses. Frames are processed on
the camera input's worker thread (newest pair only), so receiving never waits; person
answers arrive on their own callback group meanwhile. With faceSearchArea persons a frame
first waits for its person answer, whose boxes say where to look for faces.
"""

import time
from collections import deque
from pathlib import Path
from typing import Sequence

from geometry_msgs.msg import Point
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from sensor_msgs.msg import Image

from dec_common.camera_input import WARNING_PERIOD_S, RgbdFrame, RgbdInput, camera_topics
from dec_common.core import image_codec
from dec_common.core.models import resolve_model
from dec_common.core.onnx_sessions import DeviceError, ModelLoadError, used_providers
from dec_common.core.stamps import stamp_ns
from dec_common.core.tracked_objects import tracked_objects
from dec_common.core.startup_error import StartupError
from dec_common.detections_qos import DETECTIONS_QOS
from dec_common.diagnostics import ERROR, OK, WARN, percentiles
from dec_common.managed_node import ACTIVE, ManagedNode
from dec_interfaces.msg import FaceDetection, PersonDetection
from face_detection import topics
from face_detection.core import face_debug_view
from face_detection.core.face_detector import load_face_detector
from face_detection.core.face_pipeline import Face, FacePipeline
from face_detection.core.head_pose_estimator import (TurnedFaces, configured_head_pose,
                                                    load_head_pose_estimator)
from face_detection.core.model_files import how_to_get
from face_detection.core.person_tracks import PersonBoxes, PersonTracks
from face_detection.face_detection_parameters import PARAMETERS
from person_detection import topics as person_topics

PACKAGE = 'face_detection'
# Until person_detection's first answer, and for at most this long after start-up, a frame
# waits for its answer even before DDS discovery has found person_detection (0.1 to 3 s here).
PERSON_STARTUP_GRACE_S = 5.0
# Frames kept while one waits for its person answer: the next frame arrives during the wait
# and must not be dropped for it (person_detection answers in about a frame's time).
WAITING_FRAMES_WITH_PERSONS = 2
# /diagnostics levels by median frame latency, as hri_face_detect reports them
SLOW_FRAME_S, STALLED_FRAME_S = 0.5, 2.0


class FaceDetectionNode(ManagedNode):

    def __init__(self, **kwargs):
        super().__init__(PACKAGE, **kwargs)

    def configure(self) -> None:
        self.config = self.read_parameters(PARAMETERS, self._apply_parameters)
        on_device = (self.config.inferenceThreads, self.config.inferenceDevice,
                     self.config.allowDeviceFallback)
        detector = self._load_model(
            'faceDetectorModel',
            lambda path: load_face_detector(path, self.config.sixdrepnetConfidence, *on_device))
        head_pose = self._head_pose_estimator(on_device)
        pose_models = head_pose.models if isinstance(head_pose, TurnedFaces) else (head_pose,)
        provider, device_warning = used_providers(
            self.config.inferenceDevice,
            (detector.session, *(model.session for model in pose_models)))
        if device_warning:
            self.get_logger().warning(device_warning)
        self._detector = detector
        self._pipeline = FacePipeline(detector, head_pose, self.config.sixdrepnetHeadposeAngle)
        self.release_on_cleanup(delattr, self, '_pipeline')
        self.release_on_cleanup(delattr, self, '_detector')
        self._pipeline.warm_up()
        self._latencies = deque(maxlen=300)   # receipt -> publish, seconds
        self.counts = {'published': 0, 'faces': 0, 'frames_without_persons': 0,
                       'frames_searched_in_regions': 0, 'bad_person_messages': 0}
        model_names = [model.model_path.name for model in (detector, *pose_models)]
        self.diagnostics.hardware_id = f"{', '.join(model_names)} on {provider}"
        # kept over deactivations: a reactivated node does not wait out the start-up grace
        self._persons = PersonTracks(
            self.config.objectDetectionTimeout,
            source_present=lambda: self.count_publishers(person_topics.DATA) > 0,
            startup_grace_s=PERSON_STARTUP_GRACE_S) if self.config.requirePersonDetection \
            else None
        self._persons_missing = False
        self._camera = camera_topics(self.config.camera, self.config.useCompressed)
        self._summary = f"{' + '.join(model_names)} on {provider}"
        self.get_logger().info(f'configured: {self._summary}')

    def activate(self) -> None:
        self._publisher = self.create_active_publisher(FaceDetection, topics.DATA,
                                                       DETECTIONS_QOS)
        self._debug = None
        self.release_on_deactivate(setattr, self, '_debug', None)
        if self.config.verboseMode:
            self._debug = self.create_active_publisher(Image, topics.DEBUG, 1)
        # subscriptions last, the camera's very last: a subscribed node is a ready node
        if self._persons is not None:
            self.create_active_subscription(PersonDetection, person_topics.DATA,
                                            self._on_persons, DETECTIONS_QOS,
                                            callback_group=MutuallyExclusiveCallbackGroup())
        self._input = RgbdInput(self, self._camera, self._process, self.config.imageTimeout,
                                WAITING_FRAMES_WITH_PERSONS if self._persons else 1)
        self.release_on_deactivate(self._input.close)
        self.log_ready(
            f'{self._summary}, colour {self._input.topics.color}, '
            f'depth {self._input.topics.depth}, '
            'persons '
            f'{person_topics.DATA if self._persons else "not used"}')

    def _head_pose_estimator(self, on_device):
        return configured_head_pose(self.config, lambda parameter, mirror: self._load_model(
            parameter, lambda path: load_head_pose_estimator(path, *on_device,
                                                             mirror_from_yaw_deg=mirror)))

    def _load_model(self, parameter: str, load):
        name = getattr(self.config, parameter)
        path = resolve_model(PACKAGE, name, parameter, how_to_get(Path(name)))
        try:
            return load(path)
        except DeviceError as error:   # names its own parameter
            raise StartupError(str(error)) from None
        except ModelLoadError as error:
            raise StartupError(f"parameter '{parameter}': {error}") from None

    def _apply_parameters(self, config, _changes) -> None:
        self._detector.confidence_threshold = config.sixdrepnetConfidence
        self._pipeline.gaze_angle_deg = config.sixdrepnetHeadposeAngle
        if self._persons is not None:
            self._persons.timeout_s = config.objectDetectionTimeout
        if config.verboseMode and self.lifecycle_state == ACTIVE and self._debug is None:
            self._debug = self.create_active_publisher(Image, topics.DEBUG, 1)

    def _on_persons(self, msg: PersonDetection) -> None:
        try:
            self._persons.add(person_boxes(msg))
        except ValueError as error:
            self.counts['bad_person_messages'] += 1
            self.get_logger().warning(f'{person_topics.DATA}: {error}; message skipped',
                                      throttle_duration_sec=WARNING_PERIOD_S)

    def _process(self, frame: RgbdFrame) -> None:
        if self._persons is not None and self.config.faceSearchArea == 'persons':
            persons = self._persons_of(frame)
            found = self._pipeline.find(frame.color, None if persons is None else persons.xyxy)
        else:
            # the models first: person_detection works on the same frame meanwhile
            found = self._pipeline.find(frame.color)
            persons = self._persons_of(frame) if self._persons is not None else None
        self.counts['frames_searched_in_regions'] += found.regions is not None
        faces = self._pipeline.identify(found, frame.depth, frame.intrinsics, persons)
        self._publisher.publish(face_message(frame, faces))
        self._latencies.append(time.monotonic() - frame.received)
        self.counts['published'] += 1
        self.counts['faces'] += len(faces)
        if self.config.verboseMode:
            self._publish_debug(frame, faces)
            self.get_logger().info(f'{len(faces)} faces: ' + ', '.join(
                f'#{face.face_id} gaze={face.mutual_gaze} yaw={face.pose.yaw:.0f} '
                f'pitch={face.pose.pitch:.0f} roll={face.pose.roll:.0f} '
                f'z={face.depth_m:.2f}' for face in faces))

    def _persons_of(self, frame: RgbdFrame):
        persons = self._persons.for_frame(stamp_ns(frame.header.stamp))
        if persons is None:
            self.counts['frames_without_persons'] += 1
        if (persons is None) != self._persons_missing:
            # said once each way: person_detection stopped (inactive, gone) or is back
            self._persons_missing = persons is None
            if persons is None:
                self.get_logger().warning(
                    f'no person detections on {person_topics.DATA} within '
                    f'objectDetectionTimeout ({self.config.objectDetectionTimeout:g} s) of '
                    'the frame: faces get ids of their own until they come again')
            else:
                self.get_logger().info(f'person detections on {person_topics.DATA} again: '
                                       'faces tied to person tracks')
        return persons

    def _publish_debug(self, frame: RgbdFrame, faces: Sequence[Face]) -> None:
        msg = Image(header=frame.header)
        msg.encoding, msg.height, msg.width, msg.step, data = image_codec.bgr8_payload(
            face_debug_view.annotate(frame.color, faces))
        msg.data = data
        self._debug.publish(msg)

    def health(self):
        p50, p95 = percentiles(self._latencies)
        values = dict(self._input.counts, **self.counts, dropped=self._input.dropped,
                      latency_p50_s=p50, latency_p95_s=p95)
        if p50 > STALLED_FRAME_S:
            return ERROR, f'stalled: median frame latency {p50:.1f} s', values
        if p50 > SLOW_FRAME_S:
            return WARN, f'slow: median frame latency {p50 * 1000:.0f} ms', values
        return OK, 'ok', values


def person_boxes(msg: PersonDetection) -> PersonBoxes:
    """The `person` class tracks of a message as boxes; ValueError when its arrays disagree."""
    people = tracked_objects(msg)
    return PersonBoxes(people.stamp_ns, people.ids, people.xyxy)


def _point(xyz) -> Point:
    return Point(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def face_message(frame: RgbdFrame, faces: Sequence[Face]) -> FaceDetection:
    msg = FaceDetection(header=frame.header)
    msg.face_label_id = [face.face_id for face in faces]
    msg.person_label_id = [face.person_id for face in faces]
    msg.centroids = [_point((*face.centre, face.depth_m)) for face in faces]
    msg.width = [float(face.xyxy[2] - face.xyxy[0]) for face in faces]
    msg.height = [float(face.xyxy[3] - face.xyxy[1]) for face in faces]
    msg.confidences = [face.confidence for face in faces]
    msg.yaw = [float(face.pose.yaw) for face in faces]
    msg.pitch = [float(face.pose.pitch) for face in faces]
    msg.roll = [float(face.pose.roll) for face in faces]
    msg.mutual_gaze = [face.mutual_gaze for face in faces]
    msg.positions = [_point(face.position) for face in faces]
    return msg
