"""The functional core imports without ROS: every module but the ROS shell loads in a Python
where rclpy and the ROS message packages cannot be imported.

The shell is what binds the core to ROS: node classes, entry points, QoS, diagnostics
messages, launch actions. A new module is core unless it is listed here, so a core module that
picks up an rclpy import by accident fails this test.
"""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
WORKSPACE = TESTS.parent
PACKAGES = ('dec_common', 'person_detection', 'face_detection', 'speech_event', 'launch_all')

SHELL_MODULES = {
    'dec_common': {'camera_input', 'detections_qos', 'diagnostics', 'launch_actions',
                   'node_runner', 'parameters'},
    'person_detection': {'person_detection_application', 'person_detection_implementation'},
    'face_detection': {'face_detection_application', 'face_detection_implementation'},
    'speech_event': {'speech_event_application', 'speech_event_implementation',
                     'speech_event_localization', 'speech_event_recorder', 'audio_qos',
                     'recognition_diagnostics'},
    'launch_all': {'launch_all_application'},
}


def core_modules():
    for package in PACKAGES:
        for path in sorted((WORKSPACE / package / package).glob('*.py')):
            if path.stem != '__init__' and path.stem not in SHELL_MODULES[package]:
                yield f'{package}.{path.stem}'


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
    assert len(modules) > 40, modules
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
def test_the_shell_list_names_existing_modules(package):
    present = {path.stem for path in (WORKSPACE / package / package).glob('*.py')}
    assert SHELL_MODULES[package] <= present
