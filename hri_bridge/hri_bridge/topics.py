"""The REP-155 topics hri_bridge publishes, named once for the node, the tests and the
launch registry. Per-id topics exist while their id is tracked."""

FACES_TRACKED = '/humans/faces/tracked'
BODIES_TRACKED = '/humans/bodies/tracked'
PERSONS_TRACKED = '/humans/persons/tracked'
VOICES_TRACKED = '/humans/voices/tracked'
# face_<id> and gaze_<id> frames, where tf2_msgs is installed
TF = '/tf'


def face_roi(face_id: str) -> str:
    return f'/humans/faces/{face_id}/roi'


def body_roi(body_id: str) -> str:
    return f'/humans/bodies/{body_id}/roi'


def person_face_id(person_id: str) -> str:
    return f'/humans/persons/{person_id}/face_id'


def person_body_id(person_id: str) -> str:
    return f'/humans/persons/{person_id}/body_id'


def person_anonymous(person_id: str) -> str:
    return f'/humans/persons/{person_id}/anonymous'


def person_voice_id(person_id: str) -> str:
    return f'/humans/persons/{person_id}/voice_id'


def voice_speech(voice_id: str) -> str:
    return f'/humans/voices/{voice_id}/speech'
