"""The ros4hri_bridge node: the stack's faces, person tracks and attributed speech as REP-155
(ROS4HRI) topics.

Wiring only; the mapping is in core/ (hri_records, rep155_ids, normalized_roi, face_frames,
id_registry). The stack's own topics are read, never changed.
"""

import time
from typing import Dict, Tuple

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo
from std_msgs.msg import Bool, String

from dec_common.camera_input import WARNING_PERIOD_S, camera_topics
from dec_common.detections_qos import DETECTIONS_QOS
from dec_common.managed_node import ManagedNode
from dec_interfaces.msg import FaceDetection, PersonDetection, SpeakerUtterance
from face_detection import topics as face_topics
from hri_bridge import topics
from hri_bridge.core import rep155_ids
from hri_bridge.core.hri_records import bodies_from, faces_from, persons_from
from hri_bridge.core.id_registry import IdRegistry
from hri_bridge.core.rep155_ids import is_valid_topic_token
from hri_bridge.hri_bridge_parameters import PARAMETERS
from hri_msgs.msg import IdsList, LiveSpeech, NormalizedRegionOfInterest2D
from person_detection import topics as person_topics
from speech_event import topics as speech_topics

try:   # not among this machine's ROS wheels; on a ROS install it is
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError:
    TFMessage = None

NODE_NAME = 'ros4hri_bridge'
# REP-155's latched topics; a volatile subscriber (libhri's default) matches them too
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


class HriBridgeNode(ManagedNode):

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)

    def configure(self) -> None:
        self.config = self.read_parameters(PARAMETERS)

    def activate(self) -> None:
        # REP-155 ids start afresh: an id kept over a pause would name whoever came back
        self._image_size = (self.config.imageWidth, self.config.imageHeight)
        self._faces, self._bodies = (), ()
        self._registries = {kind: IdRegistry(self.config.lostIdGrace)
                            for kind in ('face', 'body', 'person', 'voice')}
        self._per_id: Dict[Tuple[str, str], list] = {}   # (kind, id) -> its publishers
        self.release_on_deactivate(self._destroy_per_id_publishers)
        self._person_links: Dict[str, Tuple[str, str]] = {}   # person -> (face, body)
        self._person_ids = []                                  # persons tracked now
        self._voice_of_person: Dict[str, str] = {}             # person -> its voice
        self._voice_links: Dict[str, str] = {}                 # person -> voice published
        self._tracked = {kind: self.create_active_publisher(IdsList, topic, LATCHED_QOS)
                         for kind, topic in (('face', topics.FACES_TRACKED),
                                             ('body', topics.BODIES_TRACKED),
                                             ('person', topics.PERSONS_TRACKED),
                                             ('voice', topics.VOICES_TRACKED))}
        self._tf = None
        if self.config.publishTf:
            if TFMessage is None:
                self.get_logger().warning(
                    'tf2_msgs is not installed: no face_<id>/gaze_<id> frames on /tf')
            else:
                self._tf = self.create_active_publisher(TFMessage, topics.TF, 100)
        # subscriptions last: a subscribed node is a ready node
        info_topic = camera_topics(self.config.camera, False).color_info
        for message_type, topic, callback, qos in (
                (CameraInfo, info_topic, self._on_camera_info, 1),
                (PersonDetection, person_topics.DATA, self._on_persons, DETECTIONS_QOS),
                (FaceDetection, face_topics.DATA, self._on_faces, DETECTIONS_QOS),
                (SpeakerUtterance, speech_topics.SPEAKER, self._on_speech, 10)):
            self.create_active_subscription(message_type, topic, callback, qos)
        self.log_ready(f'image size from {info_topic}, REP-155 under /humans')

    def _destroy_per_id_publishers(self) -> None:
        for publishers in self._per_id.values():
            for publisher in publishers:
                self.destroy_publisher(publisher)
        self._per_id.clear()

    def _on_camera_info(self, msg: CameraInfo) -> None:
        if msg.width > 0 and msg.height > 0:
            self._image_size = (msg.width, msg.height)

    def _on_persons(self, msg: PersonDetection) -> None:
        try:
            self._bodies = bodies_from(msg, self._image_size)
        except ValueError as error:
            self.get_logger().warning(f'{person_topics.DATA}: {error}; message skipped',
                                      throttle_duration_sec=WARNING_PERIOD_S)
            return
        self._publish_kind('body', msg.header, {b.id: b.roi for b in self._bodies})
        self._publish_persons(msg.header)

    def _on_faces(self, msg: FaceDetection) -> None:
        self._faces = faces_from(msg, self._image_size)
        self._publish_kind('face', msg.header, {f.id: f.roi for f in self._faces})
        self._publish_persons(msg.header)
        if self._tf is not None:
            self._publish_frames(msg.header)

    def _publish_kind(self, kind: str, header, rois) -> None:
        """The tracked list and each id's roi."""
        for rep_id in self._track(kind, header, rois):
            roi = rois[rep_id]
            self._per_id[(kind, rep_id)][0].publish(NormalizedRegionOfInterest2D(
                header=header, xmin=roi.xmin, ymin=roi.ymin, xmax=roi.xmax, ymax=roi.ymax,
                c=roi.confidence))

    def _publish_persons(self, header) -> None:
        persons = persons_from(self._bodies, self._faces)
        self._person_ids = self._track('person', header, [p.id for p in persons])
        for person in persons:
            links = (person.face_id, person.body_id)
            if self._person_links.get(person.id) != links:   # latched: on change only
                self._person_links[person.id] = links
                face_pub, body_pub, _, _ = self._per_id[('person', person.id)]
                face_pub.publish(String(data=person.face_id))
                body_pub.publish(String(data=person.body_id))
            self._publish_voice_of(person.id)
        self._publish_voices(header)

    def _on_speech(self, msg: SpeakerUtterance) -> None:
        """One attributed utterance: its voice's speech, and the voice's person."""
        voice = rep155_ids.voice_id(msg.person_label_id)
        if not is_valid_topic_token(voice):
            self.get_logger().warning(f'no REP-155 voice for person {msg.person_label_id!r}')
            return
        person = rep155_ids.person_id(msg.person_label_id) if msg.person_label_id else ''
        if person:
            self._voice_of_person[person] = voice
        self._publish_voices(msg.header, speaking=voice)
        locale = self.config.speechLocale
        self._per_id[('voice', voice)][0].publish(LiveSpeech(
            header=msg.header, final=msg.text, confidence=0.0, locale=locale,
            language=locale.replace('_', '-')))
        if person in self._person_ids:
            self._publish_voice_of(person)

    def _publish_voices(self, header, speaking: str = '') -> None:
        """The voices of the persons tracked now, and the one speaking (if any)."""
        voices = {self._voice_of_person[p] for p in self._person_ids
                  if p in self._voice_of_person}
        self._track('voice', header, sorted(voices | ({speaking} if speaking else set())))

    def _publish_voice_of(self, person: str) -> None:
        voice = self._voice_of_person.get(person)
        if voice is not None and self._voice_links.get(person) != voice:
            self._voice_links[person] = voice
            self._per_id[('person', person)][3].publish(String(data=voice))

    def _track(self, kind: str, header, ids) -> list:
        """Publish the tracked list, create and destroy per-id publishers; the ids that
        have them now, of those given."""
        ids = [rep_id for rep_id in ids if is_valid_topic_token(rep_id)]
        self._tracked[kind].publish(IdsList(header=header, ids=sorted(ids)))
        appeared, expired = self._registries[kind].update(ids, time.monotonic())
        for rep_id in appeared:
            self._per_id[(kind, rep_id)] = self._create_per_id(kind, rep_id)
        for rep_id in expired:
            for publisher in self._per_id.pop((kind, rep_id)):
                self.destroy_publisher(publisher)
            self._person_links.pop(rep_id, None)
            self._voice_links.pop(rep_id, None)
            self._voice_of_person.pop(rep_id, None)   # a long run must not keep every id
        return ids

    def _create_per_id(self, kind: str, rep_id: str) -> list:
        if kind == 'face':
            return [self.create_publisher(NormalizedRegionOfInterest2D,
                                          topics.face_roi(rep_id), LATCHED_QOS)]
        if kind == 'body':
            return [self.create_publisher(NormalizedRegionOfInterest2D,
                                          topics.body_roi(rep_id), LATCHED_QOS)]
        if kind == 'voice':
            return [self.create_publisher(LiveSpeech, topics.voice_speech(rep_id), LATCHED_QOS)]
        anonymous = self.create_publisher(Bool, topics.person_anonymous(rep_id), LATCHED_QOS)
        anonymous.publish(Bool(data=True))   # nothing here identifies people
        return [self.create_publisher(String, topics.person_face_id(rep_id), LATCHED_QOS),
                self.create_publisher(String, topics.person_body_id(rep_id), LATCHED_QOS),
                anonymous,
                self.create_publisher(String, topics.person_voice_id(rep_id), LATCHED_QOS)]

    def _publish_frames(self, header) -> None:
        transforms = []
        for face in self._faces:
            if face.frames is None:
                continue
            for prefix, frame in zip(('face_', 'gaze_'), face.frames):
                transform = TransformStamped()
                transform.header = header
                transform.child_frame_id = prefix + face.id
                (transform.transform.translation.x, transform.transform.translation.y,
                 transform.transform.translation.z) = frame.translation
                (transform.transform.rotation.x, transform.transform.rotation.y,
                 transform.transform.rotation.z, transform.transform.rotation.w) = frame.rotation
                transforms.append(transform)
        if transforms:
            self._tf.publish(TFMessage(transforms=transforms))
