"""Shared fixtures: DDS isolation, in-process nodes, node processes under timeouts.

Every pytest process (each xdist worker) claims a private ROS_DOMAIN_ID that no other live
process holds (dec_bags.dds_isolation) and localhost-only discovery, so tests never see (or
disturb) another test run, worker or ROS graph on the machine or the network.
"""

import os
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

WORKSPACE = Path(__file__).resolve().parents[1]

if os.environ.get('DEC_TESTS_WITHOUT_ROS') == '1':
    # the ROS-free tier (scripts/test --unit): a test there that needs ROS fails to import
    from without_ros import block_ros
    block_ros()

from dec_bags.dds_isolation import isolate_dds  # noqa: E402 (after the blocker)

isolate_dds()   # a domain per pytest process, localhost only
os.environ['ROS_PYTHON_CHECK_FIELDS'] = '1'                 # Humble always checks
os.environ['PYTHONUNBUFFERED'] = '1'


def _fan_recording_present() -> bool:
    from dec_bags import audio_scene
    return audio_scene.FAN_NOISE_PATH.is_file()


# Tests whose acoustics are Pepper's recorded fan noise (shared/data, not in the repository):
# without it the generator falls back to synthetic noise, which these thresholds are not for.
needs_fan_recording = pytest.mark.skipif(
    not _fan_recording_present(),
    reason='shared/data/pepper_fan_noise_48k_1s.npy is absent beside the checkout')


# Humble's own ros2 CLI and launch, installed by scripts/setup.sh from beside the checkout;
# CI always has them. Only their absence skips: present but not installed is a failure.
ROS2_HUMBLE_TOOLS = WORKSPACE.parent / 'shared' / 'tools' / 'ros2-humble'
needs_ros2_cli = pytest.mark.skipif(
    not ROS2_HUMBLE_TOOLS.is_dir(),
    reason=f'{ROS2_HUMBLE_TOOLS} (Humble\'s ros2 CLI and launch) is absent beside the checkout')


# The longest modules (`scripts/test --durations=0`, summed per module), started first: the
# xdist workers take whole files in collection order, so a long file left to the end
# would run alone on one worker while the others sit idle.
LONGEST_FIRST = ('test_lifecycle.py', 'test_speech_real_replay.py',
                 'test_speech_recognition_node.py', 'test_live_parameters.py',
                 'test_ros2_launch.py', 'test_node_startup.py', 'test_speech_localization.py',
                 'test_robot_drivers.py')


# The files whose tests judge Whisper's transcripts of live or replayed audio, one after
# another on one worker, never two of them side by side: a live transcript missed its bound
# once in a three-worker run (the live stream's timing, and so the noise the beamformer
# learns, follows the load), and Whisper is the heaviest load there is.
TRANSCRIPT_FILES = ('test_speech_real_replay.py', 'test_speech_recognition_node.py',
                    'test_speech_recognition_action.py', 'test_speech_recognition_cancel.py',
                    'test_speech_turn_end.py', 'test_speaker_matching.py')


@pytest.hookimpl(tryfirst=True)
def pytest_xdist_make_scheduler(config, log):
    """scripts/test's --dist loadfile: a file per worker, but the transcript files all on
    one. (xdist's own loadgroup renames node ids, which pytest 9 no longer reads.)"""
    if config.getvalue('dist') != 'loadfile':
        return None
    from xdist.scheduler import LoadFileScheduling

    class TranscriptFilesTogether(LoadFileScheduling):
        def _split_scope(self, nodeid):
            scope = super()._split_scope(nodeid)
            return 'transcripts' if Path(scope).name in TRANSCRIPT_FILES else scope
    return TranscriptFilesTogether(config, log)


def pytest_collection_modifyitems(items):
    # the tiers: tests/unit is ROS-free (scripts/test --unit), tests/ros starts ROS processes
    # and DDS participants; `-m ros` / `-m "not ros"` select by the same line
    for item in items:
        if Path(str(item.fspath)).parent.name == 'ros':
            item.add_marker(pytest.mark.ros)
    rank = {name: position for position, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(Path(str(item.fspath)).name, len(rank)))


def _stop_ros2_daemon():
    if os.environ.get('DEC_TESTS_WITHOUT_ROS') != '1' and shutil.which('ros2'):
        subprocess.run(['ros2', 'daemon', 'stop'], capture_output=True, timeout=60)


@pytest.fixture(scope='session', autouse=True)
def no_daemon_from_another_run():
    """The ros2 CLI's daemon outlives the process that started it; this run's domain may have
    been an earlier run's, whose daemon (seen once broken, answering every `ros2 lifecycle`
    with an error) must not answer for this run's nodes. Stopped before and after."""
    _stop_ros2_daemon()
    yield
    _stop_ros2_daemon()


def wait_for(predicate, timeout: float, interval: float = 0.02, what: str = 'condition'):
    """Poll `predicate` until it returns a truthy value; fail the test after `timeout`."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            pytest.fail(f'timed out after {timeout} s waiting for {what}')
        time.sleep(interval)


class RosHarness:
    """An rclpy context with one node spun on a background thread."""

    def __init__(self, name: str):
        import rclpy
        from dec_common.executors import MultiThreadedSpinner
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = MultiThreadedSpinner(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self.executor.spin, daemon=True)
        self._thread.start()

    def close(self):
        self.executor.shutdown()
        # destroying the node under a spin that is still running crashes in rcl (seen once,
        # a segfault, when a loaded machine kept the spin thread past a 5 s join)
        self._thread.join(timeout=60.0)
        if self._thread.is_alive():
            raise RuntimeError('the test harness executor did not stop within 60 s')
        self.node.destroy_node()
        self.context.shutdown()


@pytest.fixture
def ros():
    harness = RosHarness('test_harness')
    yield harness
    harness.close()


@pytest.fixture
def process_runner(tmp_path):
    """Start processes that are always killed at teardown; logs under tmp_path."""
    started = []

    def start(command, name='process', env=None):
        log = open(tmp_path / f'{name}.log', 'wb')
        popen = subprocess.Popen([str(c) for c in command], stdout=log,
                                 stderr=subprocess.STDOUT,
                                 env=dict(os.environ, **(env or {})), start_new_session=True)
        popen.log_path = tmp_path / f'{name}.log'
        started.append((popen, log))
        return popen

    yield start
    for popen, log in started:
        # the whole session: `ros2 run` leaves its node behind when only it is killed
        try:
            os.killpg(popen.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        popen.wait(timeout=10)
        log.close()


def log_text(popen) -> str:
    return Path(popen.log_path).read_text(errors='replace')
