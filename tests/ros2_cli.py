"""Humble's own ros2 command line (../shared/tools/ros2-humble, installed by scripts/setup.sh)
run against the workspace: `ros2 launch`, `ros2 run`, `ros2 node list` as processes under
timeouts, stopped as a terminal's Ctrl-C stops them, and a bag replayed into what they started.
"""

import os
import re
import shutil
import signal
import subprocess
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import pytest
from rosbags.highlevel import AnyReader

from conftest import WORKSPACE
from dec_bags.player import BagPlayer, EchoTracker
from dec_bags.replay import is_ready, subscribed_inputs
from dec_bags.ros_io import RECORDER_QOS, message_class
from dec_bags.typestore import typestore
from face_detection import topics as face_topics
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics

HUMBLE_TOOLS = WORKSPACE.parent / 'shared' / 'tools' / 'ros2-humble'
# setup.sh installs the tools from there where ROS comes from wheels; a ROS install has its own
needs_ros2_tools = pytest.mark.skipif(
    not HUMBLE_TOOLS.is_dir() and shutil.which('ros2') is None,
    reason=f'{HUMBLE_TOOLS} (ROS 2 Humble\'s ros2 CLI and launch) is absent beside the '
           f'checkout, and no ros2 command is installed')

# A shell of a user who sourced ROS and the workspace but not scripts/env.sh's Fast DDS
# profile, in the test's private domain (inherited from conftest's isolation).
# how long the last outputs may come after the bag's end (speech is transcribed after it ends)
_ANSWER_AFTER_PLAY_S = 10.0
USER_SHELL_ENV = {key: value for key, value in os.environ.items()
                  if key != 'FASTDDS_DEFAULT_PROFILES_FILE'}


class Ros2:
    """One `ros2 ...` command in a process group of its own, logged to `log_path`."""

    def __init__(self, args: Sequence[str], log_path: Path, env: Optional[Dict] = None):
        self.args = [str(arg) for arg in args]
        self.log_path = Path(log_path)
        self.interrupted = False
        with open(self.log_path, 'wb') as log:
            self.popen = subprocess.Popen(['ros2', *self.args], stdout=log,
                                          stderr=subprocess.STDOUT, env=env or os.environ,
                                          start_new_session=True)

    def log(self) -> str:
        return self.log_path.read_text(errors='replace')

    def running(self) -> bool:
        return self.popen.poll() is None

    def interrupt(self, timeout: float = 30.0) -> int:
        """Ctrl-C in its terminal (SIGINT to the whole group), once; its exit code. Fails the
        test when it is still running after `timeout` (and kills it)."""
        if self.running() and not self.interrupted:
            os.killpg(self.popen.pid, signal.SIGINT)
            self.interrupted = True
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            pytest.fail(f'ros2 {" ".join(self.args)} still running {timeout} s after Ctrl-C; '
                        f'log:\n{self.log()[-3000:]}')

    def kill(self) -> None:
        """SIGKILL to the group: the command and whatever it started."""
        try:
            os.killpg(self.popen.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.popen.wait(10)

    def processes(self, name: str) -> List[Tuple[str, int]]:
        """(launch's label for its output, pid) of each of `name`'s processes, in start
        order, as launch reported them."""
        return [(label, int(pid)) for label, pid in re.findall(
            rf'\[INFO\] \[({re.escape(name)}-\d+)\]: process started with pid \[(\d+)\]',
            self.log())]

    def process_ids(self, name: str) -> List[int]:
        return [pid for _label, pid in self.processes(name)]


def ros2_output(args: Sequence[str], timeout: float = 30.0,
                env: Optional[Dict] = None) -> subprocess.CompletedProcess:
    """A short `ros2` command (node list, pkg executables, daemon stop) run to its end."""
    return subprocess.run(['ros2', *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env or os.environ)


def continuous_speech_params(directory: Path) -> Path:
    """The packaged speech configuration, speech_recognition publishing every transcription
    (as launch_all/config/continuous_speech.yaml sets it) instead of serving action goals."""
    import yaml
    groups = yaml.safe_load((WORKSPACE / 'speech_event' / 'config' /
                             'speech_event_configuration.yaml').read_text())
    groups['speech_recognition']['ros__parameters']['action_server'] = False
    path = Path(directory) / 'continuous_speech.yaml'
    path.write_text(yaml.safe_dump(groups))
    return path


def ros2_on_node(args: Sequence[str], timeout: float = 60.0) -> subprocess.CompletedProcess:
    """A `ros2` command on one node (param, lifecycle), run again while it answers "Node not
    found": without the daemon each call is a new participant, whose discovery of the node
    takes 0.1 to 3 s here; the command did nothing then, so running it again is safe."""
    deadline = time.monotonic() + timeout
    while True:
        result = ros2_output(args, timeout)
        if 'Node not found' not in result.stdout + result.stderr or time.monotonic() > deadline:
            return result


def wait_until(predicate, timeout: float, what: str, interval: float = 0.1,
               while_running: Optional[Ros2] = None):
    """Poll `predicate` until truthy; fail after `timeout`, or at once when `while_running`
    has exited (with its log)."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if while_running is not None and not while_running.running():
            pytest.fail(f'ros2 {" ".join(while_running.args)} exited with code '
                        f'{while_running.popen.returncode} while waiting for {what}; log:\n'
                        f'{while_running.log()[-3000:]}')
        if time.monotonic() > deadline:
            pytest.fail(f'timed out after {timeout} s waiting for {what}')
        time.sleep(interval)


def answers_parameter_requests(node, name: str, timeout: float = 5.0) -> bool:
    """A live process serves node `name` (a graph entry can outlive a killed process; a
    service answer cannot)."""
    from rcl_interfaces.srv import ListParameters
    client = node.create_client(ListParameters, f'/{name}/list_parameters')
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            return False
        future = client.call_async(ListParameters.Request())
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.02)
        return future.done() and future.result() is not None
    finally:
        node.destroy_client(client)


# what each node logs as the last step of its start-up
_READY_LINE = r'\[{name}\]: ready: '


def wait_ready(node, names: Iterable[str], timeout: float, process: Ros2) -> None:
    """Every named node is in the graph with its input subscriptions and has logged that its
    start-up is done (a stop before that is a stop during start-up)."""
    names = list(names)
    wait_until(lambda: all(is_ready(node, NODES[name]) and
                           re.search(_READY_LINE.format(name=name), process.log())
                           for name in names), timeout,
               f'{", ".join(names)} ready', while_running=process)


def replay_into(node, bag: Path, nodes: Sequence[str], outputs: Sequence[str],
                timeout: float = 60.0) -> Counter:
    """Play the topics of `bag` that the running `nodes` read until each of `outputs` has
    answered; the messages received per output. Video frames go out in lock-step with the
    vision outputs."""
    msgtypes = {topic: msgtype for spec in NODES.values()
                for topic, msgtype in spec.outputs.items()}
    counts: Counter = Counter()
    tracker = EchoTracker()
    lock = threading.Lock()

    def received(topic, cdr):
        with lock:
            counts[topic] += 1
        tracker.notify(topic, cdr)
    subscriptions = [node.create_subscription(
        message_class(msgtypes[topic]), topic,
        lambda cdr, topic=topic: received(topic, cdr), RECORDER_QOS, raw=True)
        for topic in outputs]
    vision = [topic for topic in outputs if topic in (person_topics.DATA,
                                                      face_topics.DATA)]
    # another participant may have seen the nodes first: this one must, with their
    # subscriptions, to read their inputs (a node listed without them yet is seen at times)
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        played = [connection.topic for connection in reader.connections]
    inputs = wait_until(lambda: set(nodes) <= set(node.get_node_names()) and subscribed_inputs(
        node, [NODES[name] for name in nodes], played), 30,
        f'{", ".join(nodes)} discovered by {node.get_name()} with their subscriptions')
    player = BagPlayer(node, bag, topics=inputs, tracker=tracker,
                       lockstep={'/camera/color/image_raw': vision} if vision else None)
    deadline = time.monotonic() + timeout

    def answered():
        return all(counts[topic] for topic in outputs)
    try:
        # audio is not in lock-step: what is sent before the speech nodes have matched the
        # player is lost, so the bag goes again until every output has answered
        while not answered() and time.monotonic() < deadline:
            player.wait_for_subscribers(max(0.0, deadline - time.monotonic()))
            player.play()
            settled = min(deadline, time.monotonic() + _ANSWER_AFTER_PLAY_S)
            while not answered() and time.monotonic() < settled:
                time.sleep(0.05)
    finally:
        player.close()
        for subscription in subscriptions:
            node.destroy_subscription(subscription)
    missing = [topic for topic in outputs if not counts[topic]]
    assert not missing, f'no message on {", ".join(missing)} within {timeout} s of replay'
    return counts


def assert_clean_stops(processes: Dict[str, Ros2], timeout: float = 60.0) -> Dict[str, str]:
    """Ctrl-C in every terminal at once, then each as `assert_clean_stop`; the logs by key."""
    for process in processes.values():
        if process.running() and not process.interrupted:
            os.killpg(process.popen.pid, signal.SIGINT)
            process.interrupted = True
    deadline = time.monotonic() + timeout
    return {key: assert_clean_stop(process, max(1.0, deadline - time.monotonic()))
            for key, process in processes.items()}


def assert_clean_stop(process: Ros2, timeout: float = 30.0) -> str:
    """Ctrl-C: exit code 0 and neither a traceback nor an exception rclpy left unretrieved
    (a callback failing during the shutdown) in its log; the log."""
    code = process.interrupt(timeout)
    log = process.log()
    assert code == 0, f'ros2 {" ".join(process.args)} exited with {code}; log:\n{log[-3000:]}'
    assert 'Traceback' not in log, log[-3000:]
    assert 'exception was never retrieved' not in log, log[-3000:]
    return log
