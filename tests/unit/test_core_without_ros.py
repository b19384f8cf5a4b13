"""The functional core imports without ROS: every module in a package's core/ folder, and
the ROS API tables beside the shell (parameters, topic names), load in a Python where rclpy
and the ROS message packages cannot be imported.

The layout is the architecture: `<pkg>/<pkg>/core/` holds the algorithms (plain Python and
numpy); the top of the package holds the ROS shell (entry point, node classes, QoS,
diagnostics, launch actions) and the tables of the node's ROS API. A core module that picks
up a ROS import, or a top-level module that is neither shell nor table, fails here.
"""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parents[1]
WORKSPACE = TESTS.parent
PACKAGES = ('dec_common', 'person_detection', 'face_detection', 'speech_event', 'launch_all',
            'hri_bridge')

# the top level of each package: the ROS shell, and the ROS API tables (also ROS-free)
SHELL_MODULES = {
    'dec_common': {'camera_input', 'detections_qos', 'diagnostics', 'executors', 'input_watch',
                   'launch_actions', 'managed_node', 'node_runner', 'parameters'},
    'person_detection': {'person_detection_application', 'person_detection_implementation'},
    'face_detection': {'face_detection_application', 'face_detection_implementation'},
    'speech_event': {'speech_event_application', 'speech_event_implementation',
                     'speech_event_localization', 'speech_event_recorder',
                     'speech_event_speaker_matching', 'audio_qos',
                     'recognition_diagnostics'},
    'launch_all': {'launch_all_application'},
    'hri_bridge': {'hri_bridge_application', 'hri_bridge_implementation'},
}
API_TABLES = {
    'person_detection': {'person_detection_parameters', 'topics'},
    'face_detection': {'face_detection_parameters', 'topics'},
    'speech_event': {'speech_event_parameters', 'topics'},
    'hri_bridge': {'hri_bridge_parameters', 'topics'},
}


def core_modules():
    for package in PACKAGES:
        folder = WORKSPACE / package / package
        for path in sorted((folder / 'core').glob('*.py')):
            yield f'{package}.core.{path.stem}'
        for name in sorted(API_TABLES.get(package, ())):
            yield f'{package}.{name}'


def top_level_modules(package):
    return {path.stem for path in (WORKSPACE / package / package).glob('*.py')} - {'__init__'}


# a fresh Python: nothing of ROS imported before the blocker
_IMPORT_WITHOUT_ROS = textwrap.dedent('''
    import importlib, sys
    sys.path.insert(0, sys.argv[1])
    from without_ros import block_ros
    block_ros()
    failed = []
    for module in sys.argv[2:]:
        try:
            importlib.import_module(module)
        except Exception as error:
            failed.append(f'{module}: {type(error).__name__}: {error}')
    print('\\n'.join(failed))
    sys.exit(1 if failed else 0)
''')


def test_every_core_module_imports_with_ros_blocked():
    modules = list(core_modules())
    assert len(modules) > 60, modules
    result = subprocess.run(
        [sys.executable, '-c', _IMPORT_WITHOUT_ROS, str(TESTS), *modules],
        capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, 'core modules that need ROS:\n' + result.stdout + result.stderr


def test_the_blocker_catches_a_module_that_needs_ros():
    # the check itself: a shell module does fail under the blocker
    result = subprocess.run(
        [sys.executable, '-c', _IMPORT_WITHOUT_ROS, str(TESTS), 'dec_common.node_runner'],
        capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert 'rclpy is not available (ROS blocked' in result.stdout


@pytest.mark.parametrize('package', PACKAGES)
def test_the_top_of_each_package_is_the_shell_and_its_api_tables(package):
    assert top_level_modules(package) == SHELL_MODULES[package] | API_TABLES.get(package, set())


def test_no_two_test_files_share_a_name():
    """pytest imports the test files of tests/unit and tests/ros as top-level modules (no
    packages there): two files of one name stop the whole run at collection."""
    names = [path.name for path in TESTS.glob('*/test_*.py')]
    assert sorted(names) == sorted(set(names)), \
        sorted(name for name in set(names) if names.count(name) > 1)
