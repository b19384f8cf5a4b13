"""`ros2 run <package> <executable>` (Humble's own ros2run) for every console script in every
package's setup.py: each starts, reaches ready (its node in the graph with its input
subscriptions, created last) and stops cleanly on Ctrl-C."""

import ast

import pytest

from conftest import WORKSPACE, RosHarness
from ros2_cli import Ros2, assert_clean_stop, needs_ros2_tools, ros2_output, wait_ready

pytestmark = needs_ros2_tools

PYTHON_PACKAGES = ('dec_common', 'person_detection', 'face_detection', 'speech_event',
                   'launch_all')
STARTUP_TIMEOUT_S = 90.0


def console_scripts(package):
    """The executable names of `package`'s setup.py entry_points['console_scripts']."""
    tree = ast.parse((WORKSPACE / package / 'setup.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == 'entry_points':
            scripts = ast.literal_eval(node.value).get('console_scripts', [])
            return [script.split('=')[0].strip() for script in scripts]
    return []


EXECUTABLES = [(package, executable) for package in PYTHON_PACKAGES
               for executable in console_scripts(package)]
# arguments for a run here, and the nodes that are then ready (default: none, the executable's)
RUNS = {
    'launch_all': (['--nodes', 'speech_localization'], ['speech_localization']),
    'audio_recorder': (['--ros-args', '-p', 'output_prefix:={tmp}/recording'],
                       ['audio_recorder']),
}


@pytest.fixture(scope='module')
def graph():
    harness = RosHarness('ros2_run_test')
    yield harness.node
    harness.close()


def test_ros2_knows_every_executable_of_the_setup_files():
    assert EXECUTABLES, 'no console_scripts found in the setup files'
    for package in PYTHON_PACKAGES:
        listed = ros2_output(['pkg', 'executables', package])
        assert listed.returncode == 0, listed.stderr
        assert sorted(line.split()[1] for line in listed.stdout.splitlines()) == \
            sorted(console_scripts(package)), (package, listed.stdout)


@pytest.mark.parametrize('package, executable', EXECUTABLES,
                         ids=[executable for _package, executable in EXECUTABLES])
def test_ros2_run_starts_reaches_ready_and_stops_cleanly(graph, tmp_path, package,
                                                         executable):
    arguments, nodes = RUNS.get(executable, ([], [executable]))
    process = Ros2(['run', package, executable,
                    *(argument.format(tmp=tmp_path) for argument in arguments)],
                   tmp_path / f'{executable}.log')
    try:
        wait_ready(graph, nodes, STARTUP_TIMEOUT_S, process)
        log = assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()
    assert log.count('shutting down') == len(nodes), log
