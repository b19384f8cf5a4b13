"""Every node executable starts from its YAML configuration, stops cleanly on SIGINT and
SIGTERM, and refuses bad configuration at start-up naming the parameter."""

import signal
import subprocess
import sys

import pytest

from conftest import log_text, wait_for
from dec_bags.processes import default_params_file, executable_path
from dec_bags.replay import is_ready
from dec_common.core import exit_codes
from dec_common.core.launch_support import respawn_decision
from launch_all.core.nodes import NODES


def _command(name, *ros_args):
    spec = NODES[name]
    return [executable_path(spec), '--ros-args', '--params-file', default_params_file(spec),
            *ros_args]


@pytest.mark.parametrize('name', sorted(NODES))
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_starts_and_stops_cleanly(ros, process_runner, name, signum):
    process = process_runner(_command(name), name=name)
    wait_for(lambda: process.poll() is not None or is_ready(ros.node, NODES[name]),
             60, what=f'{name} to be ready (its input subscriptions exist)')
    assert process.poll() is None, f'{name} exited early:\n{log_text(process)}'
    process.send_signal(signum)
    assert process.wait(timeout=15) == 0, log_text(process)
    # the signal may land just before the constructor returns: both paths are clean
    assert 'shutting down' in log_text(process) or 'stopped during start-up' in log_text(process)


@pytest.mark.parametrize('name, override, named', [
    ('person_detection', 'confidenceThreshold:=1.5', 'confidenceThreshold'),
    ('person_detection', 'imageTimeout:=5', 'imageTimeout'),      # an integer for a float
    ('face_detection', 'sixdrepnetHeadposeAngle:=-3.0', 'sixdrepnetHeadposeAngle'),
    ('speech_recognition', 'device:=tpu', 'device'),
    ('speech_recognition', 'vocabulary_file:=/nonexistent/names.txt', 'vocabulary_file'),
    ('speech_localization', 'nfft:=8', 'nfft'),
    # naoqi_driver publishes no compressed-only camera (spec Table 2: not for Pepper)
    ('face_detection', 'camera:=pepper useCompressed:=true', 'useCompressed'),
])
def test_bad_configuration_fails_naming_the_parameter(process_runner, name, override, named):
    process = process_runner(_command(name, *[item for setting in override.split()
                                              for item in ('-p', setting)]), name=name)
    assert process.wait(timeout=30) == 1
    output = log_text(process)
    assert 'start-up failed' in output and f"'{named}'" in output, output


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_stop_during_start_up_is_clean(ros, process_runner, signum):
    # speech_recognition loads and warms up its models after it appears in the graph
    process = process_runner(_command('speech_recognition'), name='speech_recognition')
    wait_for(lambda: process.poll() is not None or ('speech_recognition', '/') in
             ros.node.get_node_names_and_namespaces(), 30, what='the node in the graph')
    process.send_signal(signum)
    assert process.wait(timeout=15) == 0, log_text(process)


# A node whose model load fails because the stop interrupted it, as faster-whisper's did
# ("initialization failed" when SIGTERM landed in CTranslate2's load), turned into a
# StartupError by the node as any load failure is.
_LOAD_INTERRUPTED = '''
import os, signal, sys, time
from dec_common.core.startup_error import StartupError
from dec_common.node_runner import run_node

def build():
    try:
        os.kill(os.getpid(), signal.{signal})
        time.sleep(10)
    except BaseException:
        raise StartupError('faster-whisper cannot load the model: initialization failed')

sys.exit(run_node(build))
'''


@pytest.mark.parametrize('signum', ['SIGINT', 'SIGTERM'])
def test_a_stop_that_makes_start_up_fail_is_still_a_clean_stop(signum):
    result = subprocess.run([sys.executable, '-c', _LOAD_INTERRUPTED.format(signal=signum)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert 'stopped during start-up' in result.stderr
    assert 'start-up failed' not in result.stderr


# A second Ctrl-C while the nodes built so far are destroyed after a stop during start-up
# (a terminal sends one, ros2 launch another): still a clean stop.
_SECOND_STOP_IN_CLEAN_UP = '''
import os, signal, sys, time
from rclpy.node import Node
from dec_common.node_runner import run_nodes

class Built(Node):
    def destroy_node(self):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.2)
        super().destroy_node()

def interrupted():
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(10)

sys.exit(run_nodes({'built': lambda: Built('built'), 'interrupted': interrupted}))
'''

# A callback that raises at run time: a crash (exit 70, the traceback), which launch restarts.
_CRASH_AT_RUN_TIME = '''
import sys
from rclpy.node import Node
from dec_common.node_runner import run_node

class Crashing(Node):
    def __init__(self):
        super().__init__('crashing')
        self.create_timer(0.1, self.tick)

    def tick(self):
        raise RuntimeError('a bug at run time')

sys.exit(run_node(Crashing))
'''


def test_a_second_stop_during_the_clean_up_of_start_up_is_still_clean():
    result = subprocess.run([sys.executable, '-c', _SECOND_STOP_IN_CLEAN_UP],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert 'stopped during start-up' in result.stderr and 'Traceback' not in result.stderr


def test_an_exception_at_run_time_is_a_crash_with_its_traceback():
    result = subprocess.run([sys.executable, '-c', _CRASH_AT_RUN_TIME],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == exit_codes.CRASHED == 70
    assert 'crashed: Traceback' in result.stderr and 'a bug at run time' in result.stderr
    restart, why = respawn_decision(result.returncode, respawns_so_far=0)
    assert restart and why == 'crashed (exit code 70); restart 1 of 5'
