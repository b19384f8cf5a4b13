"""The YAML files in each package's config/ mirror the node's parameter table exactly."""

from pathlib import Path

import pytest
import yaml

from face_detection.face_detection_parameters import PARAMETERS as FACE
from person_detection.person_detection_parameters import PARAMETERS as PERSON
from speech_event.speech_event_parameters import (AUDIO_RECORDER_PARAMETERS,
                                                  SPEAKER_MATCHING_PARAMETERS,
                                                  SPEECH_LOCALIZATION_PARAMETERS,
                                                  SPEECH_RECOGNITION_PARAMETERS)

WORKSPACE = Path(__file__).resolve().parents[2]
CASES = [
    ('person_detection/config/person_detection_configuration.yaml', 'person_detection', PERSON),
    ('face_detection/config/face_detection_configuration.yaml', 'face_detection', FACE),
    ('speech_event/config/speech_event_configuration.yaml', 'speech_recognition',
     SPEECH_RECOGNITION_PARAMETERS),
    ('speech_event/config/speech_event_configuration.yaml', 'speech_localization',
     SPEECH_LOCALIZATION_PARAMETERS),
    ('speech_event/config/speech_event_configuration.yaml', 'audio_recorder',
     AUDIO_RECORDER_PARAMETERS),
    ('speech_event/config/speech_event_configuration.yaml', 'speaker_matching',
     SPEAKER_MATCHING_PARAMETERS),
]


@pytest.mark.parametrize('path, node, table', CASES, ids=[c[1] for c in CASES])
def test_yaml_mirrors_the_parameter_table(path, node, table):
    values = yaml.safe_load((WORKSPACE / path).read_text())[node]['ros__parameters']
    assert list(values) == [spec.name for spec in table]
    for spec in table:
        value = values[spec.name]
        # the YAML type must be the declared type, or rclpy rejects the file
        assert type(value) is type(spec.default), (spec.name, value)
        spec.check(value)
