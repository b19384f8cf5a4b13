"""The stack's detections as REP-155 records: faces, bodies and the persons tying them.

Reads /faceDetection/data and /personDetection/data messages by their field names (any
object with those attributes: the ROS messages, or plain test doubles), so that this module
needs no ROS import.
"""

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

from dec_common.core.tracked_objects import PERSON_CLASS, tracked_objects
from hri_bridge.core import rep155_ids
from hri_bridge.core.face_frames import Frame, face_and_gaze_frames
from hri_bridge.core.normalized_roi import NormalizedRoi, normalized_roi

# person_detection may track other COCO classes; only people have REP-155 bodies
BODY_CLASS = PERSON_CLASS


@dataclass(frozen=True)
class FaceRecord:
    id: str
    roi: NormalizedRoi
    # face_<id> and gaze_<id> in the camera's optical frame; None when pose or depth unknown
    frames: Optional[Tuple[Frame, Frame]]
    # the REP-155 body of the person track the face belongs to, '' when none
    body_id: str
    # the stack's id of the owner: its person track's id, else the face's own
    owner: str


@dataclass(frozen=True)
class BodyRecord:
    id: str
    roi: NormalizedRoi
    track_id: str


@dataclass(frozen=True)
class PersonRecord:
    id: str
    face_id: str   # '' when the person has no face in view
    body_id: str   # '' when the face belongs to no person track


def faces_from(message, image_size: Tuple[int, int]) -> Tuple[FaceRecord, ...]:
    """The faces of one FaceDetection message; `image_size` is (width, height) in pixels."""
    width, height = image_size
    faces = []
    for i, label in enumerate(message.face_label_id):
        centre = message.centroids[i]
        owner_track = message.person_label_id[i]
        position = message.positions[i]
        faces.append(FaceRecord(
            id=rep155_ids.face_id(label),
            roi=normalized_roi(centre.x, centre.y, message.width[i], message.height[i],
                               message.confidences[i], width, height),
            frames=face_and_gaze_frames((position.x, position.y, position.z),
                                        message.yaw[i], message.pitch[i], message.roll[i]),
            body_id=rep155_ids.body_id(owner_track) if owner_track else '',
            owner=owner_track or label))
    return tuple(faces)


def bodies_from(message, image_size: Tuple[int, int]) -> Tuple[BodyRecord, ...]:
    """The people among the tracks of one PersonDetection message; ValueError when its
    arrays disagree."""
    width, height = image_size
    people = tracked_objects(message, (BODY_CLASS,))
    return tuple(
        BodyRecord(id=rep155_ids.body_id(track_id),
                   roi=normalized_roi(centre[0], centre[1], size[0], size[1], confidence,
                                      width, height),
                   track_id=track_id)
        for track_id, centre, size, confidence in zip(people.ids, people.centres,
                                                      people.sizes, people.confidences))


def persons_from(bodies: Sequence[BodyRecord],
                 faces: Sequence[FaceRecord]) -> Tuple[PersonRecord, ...]:
    """One person per body, with the face that face_detection gave to its track; one per
    face whose track is not among the bodies (no track, or a track from a newer or older
    person message than the bodies)."""
    body_ids = {body.id for body in bodies}
    face_of_body = {face.body_id: face.id for face in faces if face.body_id in body_ids}
    persons = [PersonRecord(rep155_ids.person_id(body.track_id), face_of_body.get(body.id, ''),
                            body.id)
               for body in bodies]
    persons += [PersonRecord(rep155_ids.person_id(face.owner), face.id, '')
                for face in faces if face.body_id not in body_ids]
    return tuple(persons)
