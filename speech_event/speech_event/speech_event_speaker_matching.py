"""The speaker_matching node: each final transcript tied to the person track who said it.

A thin ROS shell around core.speaker_matching: it keeps the recent stamped localization
estimates (/speech_localization/estimate) and person tracks (/personDetection/data, turned
into head-frame azimuths as they come), and answers every /speech_event/utterance with a
/speech_event/speaker message. Beyond the spec, and not in the robot launch file.
"""

import math

from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo

from dec_common.camera_input import WARNING_PERIOD_S, camera_topics
from dec_common.core.depth_sampling import Intrinsics
from dec_common.core.stamps import stamp_ns
from dec_common.core.startup_error import StartupError
from dec_common.detections_qos import DETECTIONS_QOS
from dec_common.managed_node import ManagedNode
from dec_interfaces.msg import PersonDetection, SoundDirection, SpeakerUtterance, Utterance
from person_detection import topics as person_topics
from speech_event import topics
from speech_event.core.speaker_matching import (CameraMount, MatchSettings, SoundEstimate,
                                                SpeakerMatcher, tracked_people)
from speech_event.speech_event_parameters import SPEAKER_MATCHING_PARAMETERS

# speech_recognition and speech_localization publish reliable, keep last 10; a deeper queue
# here absorbs a stall (estimates come at 2 Hz, utterances seconds apart)
INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                       reliability=ReliabilityPolicy.RELIABLE)
HEAD_FRAME = 'Head'


class SpeakerMatchingNode(ManagedNode):

    def __init__(self, **kwargs):
        super().__init__('speaker_matching', **kwargs)

    def configure(self) -> None:
        self.config = config = self.read_parameters(SPEAKER_MATCHING_PARAMETERS)
        for name in ('camera_translation', 'camera_rpy_deg'):
            if len(getattr(config, name)) != 3:
                raise StartupError(f"parameter '{name}' must have 3 values, not "
                                   f'{getattr(config, name)!r}')
        self._mount = CameraMount(tuple(config.camera_translation), tuple(config.camera_rpy_deg))
        self._intrinsics = None

    def activate(self) -> None:
        config = self.config
        # what was heard and seen before a deactivation is not matched with what comes after
        self._matcher = SpeakerMatcher(
            MatchSettings(config.tolerance_deg, config.localization_margin_s,
                          config.person_margin_s), config.history_s)
        self._publisher = self.create_active_publisher(SpeakerUtterance, topics.SPEAKER, 10)
        # subscriptions last: a subscribed node is a ready node
        if config.use_image_bearing:
            info_topic = camera_topics(config.camera, False).color_info
            self.create_active_subscription(CameraInfo, info_topic, self._on_camera_info, 1)
        self.create_active_subscription(SoundDirection, topics.ESTIMATE, self._on_estimate,
                                        INPUT_QOS)
        self.create_active_subscription(PersonDetection, person_topics.DATA, self._on_persons,
                                        DETECTIONS_QOS)
        self.create_active_subscription(Utterance, topics.UTTERANCE, self._on_utterance,
                                        INPUT_QOS)
        self.log_ready(
            f'{topics.UTTERANCE} tied to {person_topics.DATA} by '
            f'{topics.ESTIMATE} within {config.tolerance_deg:g} deg, on {topics.SPEAKER}; '
            f'camera at {config.camera_translation} m, rpy {config.camera_rpy_deg} deg in '
            f'{HEAD_FRAME}')

    def _on_camera_info(self, msg: CameraInfo) -> None:
        intrinsics = Intrinsics.from_k(msg.k)
        if intrinsics is not None:
            self._intrinsics = intrinsics

    def _on_estimate(self, msg: SoundDirection) -> None:
        self._matcher.add_estimate(SoundEstimate(stamp_ns(msg.header.stamp), msg.azimuth,
                                                 msg.confidence))

    def _on_persons(self, msg: PersonDetection) -> None:
        try:
            stamp, sightings = tracked_people(msg, self._mount, self._intrinsics)
        except ValueError as error:
            self.get_logger().warning(f'{person_topics.DATA}: {error}; message skipped',
                                      throttle_duration_sec=WARNING_PERIOD_S)
            return
        self._matcher.add_sightings(stamp, sightings)

    def _on_utterance(self, msg: Utterance) -> None:
        match = self._matcher.match(stamp_ns(msg.start), stamp_ns(msg.end))
        out = SpeakerUtterance(
            text=msg.text, start=msg.start, end=msg.end, azimuth=match.azimuth_deg,
            localization_estimates=match.estimates, person_label_id=match.person_label_id,
            person_azimuth=match.person_azimuth_deg, angular_difference=match.difference_deg,
            candidates=match.candidates)
        out.header.stamp = msg.start
        out.header.frame_id = HEAD_FRAME
        self._publisher.publish(out)
        said_by = (f'person {match.person_label_id} at {match.person_azimuth_deg:.1f} deg'
                   if match.person_label_id else 'nobody matched')
        sound = 'no direction' if math.isnan(match.azimuth_deg) else \
            f'{match.azimuth_deg:.1f} deg from {match.estimates} estimate(s)'
        self.get_logger().info(f'"{msg.text}": sound {sound}, {said_by} '
                               f'({match.candidates} candidate(s))')
