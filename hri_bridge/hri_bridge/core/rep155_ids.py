"""REP-155 ids from the stack's ids.

REP-155 ids are short unique strings, one namespace per kind. The stack's ids are decimal
strings: person_detection's track ids, and face_detection's face ids, which are the owning
person's track id when a face belongs to a person track, else an id of the face node's own
(from 1,000,000 up). A prefix per kind keeps the REP-155 ids apart and readable:

    body    "b<track id>"    a person track of class "person"
    face    "f<face id>"
    person  "p<track id>"    for a body (with its face, if it has one)
            "p<face id>"     for a face that belongs to no person track
    voice   "v<track id>"    the speech speaker_matching tied to a person track: one voice
                             per person, as stable as the track
            "v_unmatched"    all speech tied to nobody (no direction, nobody in view or
                             none near it): one voice, with no person

Every person is anonymous (nothing here recognises people): its id lives as long as its
track or face and is not permanent, as REP-155 allows for anonymous persons.
"""

BODY_PREFIX = 'b'
FACE_PREFIX = 'f'
PERSON_PREFIX = 'p'
VOICE_PREFIX = 'v'
UNMATCHED_VOICE_ID = VOICE_PREFIX + '_unmatched'


def body_id(track_id: str) -> str:
    return BODY_PREFIX + track_id


def face_id(face_label_id: str) -> str:
    return FACE_PREFIX + face_label_id


def person_id(stack_id: str) -> str:
    """The person of a person track (its track id) or of a face without one (its face id)."""
    return PERSON_PREFIX + stack_id


def voice_id(person_label_id: str) -> str:
    """The voice of speech speaker_matching tied to person track `person_label_id` ('' for
    nobody)."""
    return VOICE_PREFIX + person_label_id if person_label_id else UNMATCHED_VOICE_ID


def is_valid_topic_token(rep_id: str) -> bool:
    """Whether `rep_id` can be one name token of a ROS topic (letters, digits, '_')."""
    return bool(rep_id) and all(c.isalnum() or c == '_' for c in rep_id) and rep_id.isascii()
