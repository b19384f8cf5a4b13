"""Each parameter's meaning is written once, in its node's ParameterSpec table: the READMEs'
parameter tables and the config/ YAML comments are written from it (scripts/parameter_docs)
and must not drift."""


import pytest

from dec_bags import parameter_docs
from dec_common.core.parameter_spec import ParameterSpec


def test_the_readmes_and_yaml_comments_are_those_the_parameter_tables_give(capsys):
    assert parameter_docs.main(['--check']) == 0, capsys.readouterr().err


def test_a_row_says_type_default_range_and_whether_it_is_live():
    spec = ParameterSpec('imageTimeout', 5.0, 'Seconds without images.', minimum=0.1,
                         maximum=3600.0, live=True)
    assert parameter_docs.table([spec]).splitlines()[-1] == \
        '| `imageTimeout` | double | `5.0` | 0.1 – 3600.0 | live | Seconds without images. |'
    choice = ParameterSpec('beamformer', 'mvdr', 'What Whisper hears.',
                           choices=('mvdr', 'channel'))
    assert '| string | `mvdr` | `mvdr`, `channel` | read-only |' in parameter_docs.table([choice])
    assert parameter_docs.comment(choice, '    ') == [
        '    # What Whisper hears. One of: mvdr, channel.']
    assert parameter_docs.type_name(ParameterSpec('targetClasses', ['person'], '')) == \
        'string[]'
    angle = ParameterSpec('turnedHeadPoseYaw', 20.0, '|yaw| from which.')
    assert parameter_docs.table([angle]).endswith('| read-only | \\|yaw\\| from which. |')


def test_a_yaml_key_without_a_parameter_and_a_readme_without_markers_are_named():
    specs = {'node': (ParameterSpec('a', 1, 'The a.'),)}
    assert parameter_docs.with_comments('node:\n  ros__parameters:\n    # old\n    a: 2\n',
                                        specs, 'x.yaml') == \
        'node:\n  ros__parameters:\n    # The a.\n    a: 2\n'
    with pytest.raises(ValueError, match='x.yaml: node.b is not one of its parameters'):
        parameter_docs.with_comments('node:\n  ros__parameters:\n    b: 2\n', specs, 'x.yaml')
    with pytest.raises(ValueError, match='README.md: no "<!-- parameters: node -->"'):
        parameter_docs.with_tables('# a readme\n', {'node': ''}, 'README.md')
