"""Every launch file started with Humble's own `ros2 launch` in the private test domain, with
its documented arguments: its nodes come up, answer a replayed bag, and stop cleanly on
Ctrl-C; a crashed node is restarted, a node that fails start-up is not; every node is listed
by `ros2 node list` from a user's shell, with and without the daemon."""

import os
import re
import signal

import pytest

from conftest import RosHarness
from dec_bags import audio_scene, rgbd_scene
from dec_bags.generate import BagScenario, write_bag
from dec_bags.replay import is_ready
from dec_common.core.launch_support import MAX_RESPAWNS
from launch_all.core.nodes import DEFAULT_NODES, NODES
from ros2_cli import (USER_SHELL_ENV, Ros2, answers_parameter_requests, assert_clean_stop,
                      continuous_speech_params, needs_ros2_tools, replay_into, ros2_output,
                      wait_ready, wait_until)
from face_detection import topics as face_topics
from hri_bridge import topics as hri_topics
from person_detection import topics as person_topics
from speech_event import topics as speech_topics

pytestmark = needs_ros2_tools

STARTUP_TIMEOUT_S = 90.0
HARNESS = 'ros2_launch_test'   # this test's own node, in the graph beside the launched ones
STACK_OUTPUTS = (person_topics.DATA, face_topics.DATA, speech_topics.TEXT,
                 speech_topics.AZIMUTH)


@pytest.fixture(scope='module')
def graph():
    harness = RosHarness(HARNESS)
    yield harness.node
    harness.close()


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    """2 s of people walking (RealSense topic names) and 'please follow me' from the left,
    with the silence after it that ends the utterance."""
    scenario = BagScenario('walk_and_request', rgbd_scene.people_walk(n_frames=30),
                           audio_scene.AudioScenario(4.0, [audio_scene.Utterance(
                               'please follow me', 0.5, 90.0)]))
    return write_bag(scenario, tmp_path_factory.mktemp('bags'))


@pytest.fixture(scope='module')
def continuous_speech(tmp_path_factory):
    return continuous_speech_params(tmp_path_factory.mktemp('speech'))


def launch(tmp_path, package, launch_file, *arguments):
    return Ros2(['launch', package, launch_file, *arguments], tmp_path / f'{launch_file}.log')


def yaml_file(directory, name, text):
    path = directory / name
    path.write_text(text)
    return path


@pytest.fixture(scope='module')
def stack(graph, continuous_speech, tmp_path_factory):
    """launch_all.launch.py replaying a bag: no driver, an overriding person_params file."""
    directory = tmp_path_factory.mktemp('stack')
    person = yaml_file(directory, 'person.yaml',
                       'person_detection:\n  ros__parameters:\n    confidenceThreshold: 0.35\n')
    process = launch(directory, 'launch_all', 'launch_all.launch.py', 'launch_camera:=false',
                     'camera:=realsense', 'nodes:=all', f'person_params:={person}',
                     f'speech_params:={continuous_speech}')
    try:
        wait_ready(graph, DEFAULT_NODES, STARTUP_TIMEOUT_S, process)
        yield process
    finally:
        if process.running():
            process.kill()


def test_the_stack_starts_with_its_arguments(stack):
    # a fresh ros2 process may not have discovered the node yet ("Node not found")
    value = wait_until(lambda: ros2_output(['param', 'get', '--no-daemon', '/person_detection',
                                            'confidenceThreshold']).stdout, 30,
                       "ros2 param get of person_detection's confidenceThreshold")
    assert value.strip() == 'Double value is: 0.35', value
    assert stack.process_ids('person_detection') and stack.process_ids('face_detection')


def listed_nodes(command):
    """The stack's nodes that `ros2 <command>` lists from a user's shell (no Fast DDS
    profile); fails on an error. The test session's own nodes share the domain (this
    module's harness, and once in CI another test's harness not yet gone): not counted."""
    expected = {f'/{name}' for name in DEFAULT_NODES}
    result = ros2_output(command, env=USER_SHELL_ENV)
    assert result.returncode == 0, result.stdout + result.stderr
    return set(result.stdout.split()) & expected


def test_the_first_node_list_from_a_user_shell_lists_every_node(stack):
    """It asks the daemon the launch file started, which has discovered the nodes as they
    came up (without that daemon, 3 of 10 first listings were complete here)."""
    try:
        assert listed_nodes(['node', 'list']) == {f'/{name}' for name in DEFAULT_NODES}
    finally:
        ros2_output(['daemon', 'stop'], env=USER_SHELL_ENV)


def test_a_node_list_without_the_daemon_lists_every_node_in_time(stack):
    """A fresh process discovers each node in up to seconds; --spin-time 3 covers that
    (the default 0.5 s listed all 4 in 1-3 of 10 tries here)."""
    wait_until(lambda: listed_nodes(['node', 'list', '--no-daemon', '--spin-time', '3']) ==
               {f'/{name}' for name in DEFAULT_NODES}, 30,
               'ros2 node list --no-daemon to list the four nodes', while_running=stack)


def test_the_stack_answers_a_replayed_bag(stack, graph, bag):
    counts = replay_into(graph, bag, DEFAULT_NODES, STACK_OUTPUTS)
    assert counts[person_topics.DATA] >= 1 and counts[face_topics.DATA] >= 1


def test_a_killed_node_is_restarted(stack, graph):
    first, = stack.process_ids('speech_localization')
    os.kill(first, signal.SIGKILL)
    wait_until(lambda: len(stack.processes('speech_localization')) == 2, 30,
               'speech_localization started again', while_running=stack)
    (_, killed), (label, restarted) = stack.processes('speech_localization')
    assert restarted != killed
    # ready: its own start-up message, a live parameter service, its inputs in the graph
    wait_until(lambda: re.search(rf'\[{label}\] \[INFO\] [^\n]* ready: ', stack.log()),
               STARTUP_TIMEOUT_S, 'the restarted speech_localization ready',
               while_running=stack)
    # a request sent before the new server has matched this client is lost: ask again
    wait_until(lambda: answers_parameter_requests(graph, 'speech_localization', timeout=2.0),
               30, 'an answer from the restarted speech_localization', while_running=stack)
    assert is_ready(graph, NODES['speech_localization'])
    assert f'[speech_localization] crashed (killed by signal 9); restart 1 of {MAX_RESPAWNS}' \
        in stack.log()


def test_the_stack_stops_cleanly_on_ctrl_c(stack):
    log = assert_clean_stop(stack)
    finished = re.findall(r'\[INFO\] \[(\w+)-\d+\]: process has finished cleanly', log)
    # the four running nodes, the restarted speech_localization among them
    assert sorted(name for name in finished if name in DEFAULT_NODES) == sorted(DEFAULT_NODES)


def test_a_node_failing_start_up_is_not_restarted(graph, tmp_path):
    bad = yaml_file(tmp_path, 'bad.yaml',
                    'person_detection:\n  ros__parameters:\n    confidenceThreshold: 7.0\n')
    process = launch(tmp_path, 'launch_all', 'launch_all.launch.py', 'launch_camera:=false',
                     'nodes:=person_detection,speech_localization', f'person_params:={bad}')
    try:
        wait_until(lambda: 'start-up failed (exit code 1' in process.log(), STARTUP_TIMEOUT_S,
                   "person_detection's start-up failure", while_running=process)
        # the others keep running
        wait_ready(graph, ['speech_localization'], STARTUP_TIMEOUT_S, process)
        log = assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()
    assert len(process.process_ids('person_detection')) == 1, log
    assert "start-up failed: parameter 'confidenceThreshold'" in log, log
    assert '[person_detection] start-up failed (exit code 1, the reason is above); ' \
        'not restarted' in log, log


DRIVERS = ['robot_ip', 'robot_port', 'network_interface', 'password', 'driver_layout']


@pytest.mark.parametrize('package, launch_file, documented', [
    ('launch_all', 'launch_all.launch.py',
     ['nodes', 'camera', 'launch_camera', 'audio_topic', 'person_params', 'face_params',
      'speech_params', *DRIVERS, 'autostart']),
    ('person_detection', 'person_detection_launch_robot.launch.py',
     ['params_file', 'launch_camera', *DRIVERS, 'autostart']),
    ('face_detection', 'face_detection_launch_robot.launch.py',
     ['launch_camera', 'launch_person_detection', 'face_params_file', 'person_params_file',
      *DRIVERS, 'autostart']),
    ('speech_event', 'speech_event_launch_robot.launch.py', ['params_file', *DRIVERS,
                                                             'autostart']),
    ('hri_bridge', 'hri_bridge_launch.launch.py', ['params_file', 'autostart']),
], ids=['launch_all', 'person_detection', 'face_detection', 'speech_event', 'hri_bridge'])
def test_each_launch_file_declares_its_documented_arguments(package, launch_file, documented):
    shown = ros2_output(['launch', package, launch_file, '--show-args'])
    assert shown.returncode == 0, shown.stdout + shown.stderr
    assert re.findall(r"^    '(\w+)':$", shown.stdout, re.MULTILINE) == documented, shown.stdout


@pytest.mark.parametrize('package, launch_file, arguments, nodes, outputs', [
    ('person_detection', 'person_detection_launch_robot.launch.py', ['launch_camera:=false'],
     ['person_detection'], [person_topics.DATA]),
    ('face_detection', 'face_detection_launch_robot.launch.py', ['launch_camera:=false'],
     ['person_detection', 'face_detection'], [person_topics.DATA, face_topics.DATA]),
    ('speech_event', 'speech_event_launch_robot.launch.py', ['params_file:={speech}'],
     ['speech_recognition', 'speech_localization'],
     [speech_topics.TEXT, speech_topics.AZIMUTH]),
], ids=['person_detection', 'face_detection', 'speech_event'])
def test_each_package_launch_file_runs(graph, bag, continuous_speech, tmp_path, package,
                                       launch_file, arguments, nodes, outputs):
    process = launch(tmp_path, package, launch_file,
                     *(argument.format(speech=continuous_speech) for argument in arguments))
    try:
        wait_ready(graph, nodes, STARTUP_TIMEOUT_S, process)
        replay_into(graph, bag, nodes, outputs)
        assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()


def test_the_hri_bridge_launch_file_runs_beside_the_vision_nodes(graph, bag, tmp_path):
    vision = launch(tmp_path, 'face_detection', 'face_detection_launch_robot.launch.py',
                    'launch_camera:=false')
    bridge = launch(tmp_path, 'hri_bridge', 'hri_bridge_launch.launch.py')
    try:
        wait_ready(graph, ['person_detection', 'face_detection'], STARTUP_TIMEOUT_S, vision)
        wait_ready(graph, ['ros4hri_bridge'], STARTUP_TIMEOUT_S, bridge)
        replay_into(graph, bag, ['person_detection', 'face_detection', 'ros4hri_bridge'],
                    [person_topics.DATA, face_topics.DATA, hri_topics.BODIES_TRACKED,
                     hri_topics.FACES_TRACKED])
        assert_clean_stop(bridge)
        assert_clean_stop(vision)
    finally:
        for process in (bridge, vision):
            if process.running():
                process.kill()
