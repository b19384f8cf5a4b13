"""Every node of the stack is a managed (lifecycle) node, driven with Humble's own
`ros2 lifecycle` as a robot engineer types it: started unconfigured (autostart:=false), listed,
configured, activated, answering its input, deactivated (its topics gone from the graph, the
input unanswered), activated again and answering again, then stopped with Ctrl-C. Also: a
configure that fails on a bad parameter, Ctrl-C in every state, /diagnostics reporting the
state, the whole stack launched unconfigured and brought up, and face_detection beside an
inactive person_detection."""

import threading
from collections import Counter

import pytest

from conftest import RosHarness
from face_test_bags import rewrite
from lifecycle_api import LifecycleApi
from dec_bags import audio_scene, rgbd_scene
from dec_bags.generate import BagScenario, write_bag
from dec_bags.player import BagPlayer
from dec_bags.ros_io import message_class
from dec_common.detections_qos import DETECTIONS_QOS
from dec_interfaces.msg import PersonDetection, Utterance
from diagnostic_msgs.msg import DiagnosticArray
from face_detection import topics as face_topics
from geometry_msgs.msg import Point
from hri_bridge import topics as hri_topics
from launch_all.core.nodes import DEFAULT_NODES, NODES
from person_detection import topics as person_topics
from ros2_cli import (Ros2, assert_clean_stop, assert_clean_stops, needs_ros2_tools,
                      replay_into, ros2_on_node, ros2_output, wait_until)
from speech_event import topics as speech_topics

pytestmark = needs_ros2_tools

STARTUP_TIMEOUT_S = 90.0
# a node's own entities in every state: not topics of its work
LIFECYCLE_TOPICS = {'/diagnostics', '/rosout', '/parameter_events'}


@pytest.fixture(scope='module')
def graph():
    harness = RosHarness('lifecycle_test')
    yield harness.node
    harness.close()


@pytest.fixture(scope='module')
def api(graph):
    client = LifecycleApi()
    yield client
    client.close()


@pytest.fixture(scope='module')
def video_bag(tmp_path_factory):
    return write_bag(BagScenario('walk', rgbd_scene.people_walk(n_frames=12)),
                     tmp_path_factory.mktemp('video'))


@pytest.fixture(scope='module')
def speech_bag(tmp_path_factory):
    """'please follow me' from the left, with the silence after it that ends the utterance."""
    return write_bag(BagScenario('request', audio=audio_scene.AudioScenario(
        3.5, [audio_scene.Utterance('please follow me', 0.5, 90.0)])),
        tmp_path_factory.mktemp('speech'))


def later(bag, out, seconds: int):
    """`bag` with every stamp `seconds` later: a replay that continues the one before (the
    same stamps again would find the first replay's person answers)."""
    def shifted(_topic, _index, message):
        message.header.stamp.sec += seconds
        return message
    return rewrite(bag, out, change=shifted)


def lifecycle(*arguments) -> str:
    result = ros2_on_node(['lifecycle', *arguments])
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def state_of(name: str) -> str:
    """'unconfigured', 'inactive', 'active' or 'finalized', as `ros2 lifecycle get` says."""
    return lifecycle('get', f'/{name}').split()[0]


def transition(name: str, step: str) -> None:
    output = lifecycle('set', f'/{name}', step)
    assert 'Transitioning successful' in output, f'{step} of {name}: {output}'


def work_topics(graph, name: str, publishers: bool):
    """The topics the node publishes (or subscribes), but its lifecycle's own."""
    entries = (graph.get_publisher_names_and_types_by_node if publishers else
               graph.get_subscriber_names_and_types_by_node)(name, '/')
    return {topic for topic, _types in entries} - LIFECYCLE_TOPICS - {
        f'/{name}/transition_event'}


def run_unconfigured(tmp_path, case, parameters=None) -> Ros2:
    """`ros2 run` of a node case with autostart:=false (and the case's parameters, or
    `parameters`); not waited for."""
    package, executable, name, case_parameters, _answering = NODE_CASES[case]
    parameters = case_parameters if parameters is None else parameters
    return Ros2(['run', package, executable, '--ros-args', '-p', 'autostart:=false',
                 *[item for parameter in parameters
                   for item in ('-p', parameter.format(tmp=tmp_path))]],
                tmp_path / f'{name}.log')


def start_unconfigured(tmp_path, api, case, parameters=None) -> Ros2:
    """`run_unconfigured`, waited for until it is listed."""
    process = run_unconfigured(tmp_path, case, parameters)
    api.wait_listed([NODE_CASES[case][2]], STARTUP_TIMEOUT_S, running=[process])
    return process


class DiagnosticsWatch:
    """The newest /diagnostics status of each node, as key-value dicts."""

    def __init__(self, node):
        self._lock = threading.Lock()
        self._latest = {}
        self._subscription = node.create_subscription(DiagnosticArray, '/diagnostics',
                                                      self._on_array, 50)

    def _on_array(self, msg):
        with self._lock:
            for status in msg.status:
                self._latest[status.name] = dict(
                    {value.key: value.value for value in status.values},
                    level=int.from_bytes(status.level, 'little'), message=status.message)

    def of(self, name: str) -> dict:
        with self._lock:
            return dict(self._latest.get(name, {}))


def _replayed(bag, outputs):
    return lambda graph, name: replay_into(graph, bag, [name], outputs)


def _answers_published(message_type, topic, message, output, graph, name, qos=10):
    """Publish `message` on `topic` (with the QoS the stack gives it) until `output` has a
    message; the count."""
    counts = Counter()
    subscription = graph.create_subscription(
        message_class(NODES[name].outputs[output]), output,
        lambda _msg: counts.update([output]), 10)
    publisher = graph.create_publisher(message_type, topic, qos)
    try:
        # matched both ways first, so that a miss below is the node's, not discovery's
        wait_until(lambda: publisher.get_subscription_count() and graph.count_publishers(output),
                   30, f'{name} to subscribe {topic} and publish {output}')
        wait_until(lambda: (publisher.publish(message), counts[output])[1], 30,
                   f'{name} to answer on {output} (its subscriptions to {topic}: '
                   f'{publisher.get_subscription_count()}, publishers of {output}: '
                   f'{graph.count_publishers(output)})')
    finally:
        graph.destroy_publisher(publisher)
        graph.destroy_subscription(subscription)
    return counts


def _person_message() -> PersonDetection:
    msg = PersonDetection()
    msg.header.frame_id = 'camera_color_optical_frame'
    msg.person_label_id, msg.class_names, msg.class_ids = ['1'], ['person'], [0]
    msg.confidences, msg.width, msg.height = [0.9], [80.0], [200.0]
    msg.centroids, msg.positions = [Point(x=320.0, y=240.0, z=2.0)], [Point(z=2.0)]
    return msg


def _utterance_message() -> Utterance:
    msg = Utterance(text='hello pepper')
    msg.header.stamp.sec = msg.start.sec = msg.end.sec = 100
    return msg


def _recorded(speech_bag):
    """audio_recorder answers by writing: its /diagnostics count of frames written grows."""
    def answer(graph, name):
        watch = DiagnosticsWatch(graph)
        wait_until(lambda: watch.of(name), 10, f'/diagnostics of {name}')
        before = int(watch.of(name)['frames written'])
        player = BagPlayer(graph, speech_bag, topics=[speech_topics.MICROPHONE])
        try:
            player.wait_for_subscribers(30)
            player.play(lockstep=False)
        finally:
            player.close()
        wait_until(lambda: int(watch.of(name).get('frames written', 0)) > before, 10,
                   f'{name} to record the replayed audio')
    return answer


# (package, executable, node name, parameters, how it is asked to answer)
NODE_CASES = {
    'person_detection': ('person_detection', 'person_detection', 'person_detection', (),
                         lambda bags: _replayed(bags['video'], [person_topics.DATA])),
    'face_detection': ('face_detection', 'face_detection', 'face_detection', (),
                       lambda bags: _replayed(bags['video'], [face_topics.DATA])),
    'speech_recognition': ('speech_event', 'speech_recognition', 'speech_recognition',
                           ('action_server:=false',),
                           lambda bags: _replayed(bags['speech'], [speech_topics.TEXT])),
    'speech_localization': ('speech_event', 'speech_localization', 'speech_localization', (),
                            lambda bags: _replayed(bags['speech'], [speech_topics.AZIMUTH])),
    'audio_recorder': ('speech_event', 'audio_recorder', 'audio_recorder',
                       ('output_prefix:={tmp}/recording',),
                       lambda bags: _recorded(bags['speech'])),
    'speaker_matching': ('speech_event', 'speaker_matching', 'speaker_matching', (),
                         lambda bags: lambda graph, name: _answers_published(
                             Utterance, speech_topics.UTTERANCE, _utterance_message(),
                             speech_topics.SPEAKER, graph, name)),
    'ros4hri_bridge': ('hri_bridge', 'ros4hri_bridge', 'ros4hri_bridge', (),
                       lambda bags: lambda graph, name: _answers_published(
                           PersonDetection, person_topics.DATA, _person_message(),
                           hri_topics.BODIES_TRACKED, graph, name, DETECTIONS_QOS)),
}


@pytest.mark.parametrize('case', NODE_CASES, ids=list(NODE_CASES))
def test_each_node_is_configured_activated_deactivated_and_activated_again(
        graph, api, video_bag, speech_bag, tmp_path, case):
    name, answering = NODE_CASES[case][2], NODE_CASES[case][4]
    answer = answering({'video': video_bag, 'speech': speech_bag})
    process = start_unconfigured(tmp_path, api, case)
    try:
        # as a user's fresh `ros2 lifecycle` sees the graph: it (or the daemon it asks) may
        # not have discovered the node yet ("Node not found", or a listing without it)
        wait_until(lambda: f'/{name}' in lifecycle('nodes').split(), 30,
                   f'/{name} listed by ros2 lifecycle nodes', while_running=process)
        wait_until(lambda: ros2_output(['lifecycle', 'get', f'/{name}'], 60).returncode == 0,
                   30, f'ros2 lifecycle get /{name} to answer', while_running=process)
        assert state_of(name) == 'unconfigured'
        transition(name, 'configure')
        assert state_of(name) == 'inactive'
        # configured, not active: nothing of its work in the graph
        assert work_topics(graph, name, publishers=True) == set()
        assert work_topics(graph, name, publishers=False) == set()
        # the same services from this process: the rest of the way without a CLI process
        api.transition([name], 'activate')
        wait_until(lambda: work_topics(graph, name, publishers=False), 10,
                   f'{name} subscribing its inputs')
        answer(graph, name)
        api.transition([name], 'deactivate')
        wait_until(lambda: not work_topics(graph, name, publishers=True) and
                   not work_topics(graph, name, publishers=False), 10,
                   f'{name} without its topics once inactive')
        api.transition([name], 'activate')
        answer(graph, name)
        assert api.states([name]) == {name: 'active'}
        log = assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()
    assert log.count('ready: ') >= 2, log


STATES = {'unconfigured': ((), 'unconfigured'),
          'inactive': (('configure',), 'inactive'),
          'active': (('configure', 'activate'), 'active'),
          'cleaned-up': (('configure', 'activate', 'deactivate', 'cleanup'), 'unconfigured'),
          'finalized': (('shutdown',), 'finalized')}


# Ctrl-C while active ends every node's test above; here each node in the other states (and
# person_detection, which has the most to release, after a cleanup too)
CTRL_C_CASES = {'unconfigured': list(NODE_CASES), 'inactive': list(NODE_CASES),
                'finalized': list(NODE_CASES), 'active': ['person_detection'],
                'cleaned-up': ['person_detection']}


@pytest.mark.parametrize('state', CTRL_C_CASES)
def test_ctrl_c_stops_each_node_cleanly_in_every_state(graph, api, tmp_path, state):
    """Each node in its own `ros2 run`, all started at once, brought to `state` and stopped
    with Ctrl-C in its terminal."""
    steps, final = STATES[state]
    processes = {NODE_CASES[case][2]: run_unconfigured(tmp_path, case)
                 for case in CTRL_C_CASES[state]}
    try:
        api.wait_listed(processes, STARTUP_TIMEOUT_S, running=processes.values())
        for step in steps:
            api.transition(processes, step)
        assert api.states(processes) == dict.fromkeys(processes, final)
        logs = assert_clean_stops(processes)
    finally:
        for process in processes.values():
            if process.running():
                process.kill()
    for name, log in logs.items():
        assert log.count('shutting down') == 1, f'{name}:\n{log}'


def test_the_stack_in_one_process_waits_unconfigured_and_comes_up(graph, api, video_bag,
                                                                  tmp_path):
    """launch_all --autostart false: its nodes go through the same transitions."""
    names = ['person_detection', 'speech_localization']
    process = Ros2(['run', 'launch_all', 'launch_all', '--nodes', ','.join(names),
                    '--autostart', 'false'], tmp_path / 'launch_all.log')
    try:
        api.wait_listed(names, STARTUP_TIMEOUT_S, running=[process])
        assert api.states(names) == dict.fromkeys(names, 'unconfigured')
        api.transition(names, 'configure')
        api.transition(names, 'activate')
        replay_into(graph, video_bag, ['person_detection'], [person_topics.DATA])
        api.transition(['person_detection'], 'deactivate')
        assert state_of('person_detection') == 'inactive'
        log = assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()
    assert log.count('shutting down') == 2, log


def test_a_failing_configure_names_the_parameter_and_leaves_the_node_unconfigured(
        graph, api, tmp_path):
    watch = DiagnosticsWatch(graph)
    process = start_unconfigured(tmp_path, api, 'person_detection',
                                 ['modelFile:=no_such_model.onnx'])
    try:
        # as Humble's ros2lifecycle says it: on stderr
        failed = ros2_on_node(['lifecycle', 'set', '/person_detection', 'configure'])
        assert 'Transitioning failed' in failed.stderr, failed.stdout + failed.stderr
        assert api.states(['person_detection']) == {'person_detection': 'unconfigured'}
        wait_until(lambda: 'configure failed' in watch.of('person_detection').get('message', ''),
                   10, "/diagnostics to report the failed configure")
        report = watch.of('person_detection')
        assert report['level'] == 2 and report['lifecycle state'] == 'unconfigured', report
        assert "parameter 'modelFile'" in report['message'], report
        log = assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()
    # the start-up error's own words, in the log too
    assert "configure failed: model 'no_such_model.onnx' (parameter 'modelFile') not found" \
        in log, log


def test_diagnostics_report_each_state(graph, api, tmp_path):
    watch = DiagnosticsWatch(graph)
    process = start_unconfigured(tmp_path, api, 'speech_localization')
    try:
        for step, state in ((None, 'unconfigured'), ('configure', 'inactive'),
                            ('activate', 'active'), ('deactivate', 'inactive')):
            if step:
                api.transition(['speech_localization'], step)
            wait_until(lambda state=state: watch.of('speech_localization').get(
                'lifecycle state') == state, 10, f'/diagnostics to say {state}')
        assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()


def test_the_stack_launched_unconfigured_comes_up_with_ros2_lifecycle(graph, api, video_bag,
                                                                      tmp_path):
    """autostart:=false: every node of the launch waits unconfigured; configured and
    activated with `ros2 lifecycle set`, the stack answers; face_detection beside an
    inactive person_detection answers without person tracks and says so once."""
    process = Ros2(['launch', 'launch_all', 'launch_all.launch.py', 'launch_camera:=false',
                    'camera:=realsense', 'autostart:=false'], tmp_path / 'launch.log')
    try:
        api.wait_listed(DEFAULT_NODES, STARTUP_TIMEOUT_S, running=[process])
        wait_until(lambda: {f'/{n}' for n in DEFAULT_NODES} <= set(lifecycle('nodes').split()),
                   30, 'the stack listed by ros2 lifecycle nodes', while_running=process)
        assert api.states(DEFAULT_NODES) == dict.fromkeys(DEFAULT_NODES, 'unconfigured')
        api.transition(DEFAULT_NODES, 'configure')
        api.transition(DEFAULT_NODES, 'activate')
        replay_into(graph, video_bag, ['person_detection', 'face_detection'],
                    [person_topics.DATA, face_topics.DATA])
        api.transition(['person_detection'], 'deactivate')
        wait_until(lambda: not graph.count_publishers(person_topics.DATA), 10,
                   'person_detection to stop publishing')
        said_before = len(process.log())
        replay_into(graph, later(video_bag, tmp_path / 'later', 10), ['face_detection'],
                    [face_topics.DATA])
        said = wait_until(lambda: process.log()[said_before:].count(
            'no person detections on /personDetection/data'), 10,
            'face_detection to say that person detections stopped')
        assert said == 1, process.log()[said_before:]
        api.transition(['person_detection'], 'activate')
        replay_into(graph, later(video_bag, tmp_path / 'latest', 20),
                    ['person_detection', 'face_detection'], [person_topics.DATA, face_topics.DATA])
        log = assert_clean_stop(process)
    finally:
        if process.running():
            process.kill()
    assert 'person detections on /personDetection/data again' in log, log


def _goal_answer(client, tries: int = 3, seconds: float = 10.0):
    """The answer to a goal, sent again while none comes: the server may answer a new
    client's first request before it has matched the client's response reader, and the
    answer then reaches no one (seen once: the node logged its rejection, the test waited
    30 s). Only for a goal the node must reject: resending changes nothing then."""
    from dec_interfaces.action import SpeechRecognition
    for _ in range(tries):
        answered = threading.Event()
        future = client.send_goal_async(SpeechRecognition.Goal(wait=5.0))
        future.add_done_callback(lambda _future: answered.set())
        if answered.wait(seconds):
            return future.result()
    raise AssertionError(f'no answer to {tries} goals in {seconds:g} s each')


def test_speech_goals_follow_the_state_and_set_enabled_keeps_its_meaning(graph, api, tmp_path):
    """Action mode: a goal sent to an inactive node is rejected; one being served when the
    node is deactivated is aborted; set_enabled answers in both states."""
    from rclpy.action import ActionClient
    from std_srvs.srv import SetBool
    from action_msgs.msg import GoalStatus
    from dec_interfaces.action import SpeechRecognition
    from speech_feed import Goal, wait_future

    process = start_unconfigured(tmp_path, api, 'speech_recognition', parameters=[])  # action
    client = ActionClient(graph, SpeechRecognition, speech_topics.RECOGNITION_ACTION)
    enable = graph.create_client(SetBool, speech_topics.SET_ENABLED)
    try:
        api.transition(['speech_recognition'], 'configure')
        assert client.wait_for_server(timeout_sec=30)
        assert not _goal_answer(client).accepted
        assert enable.wait_for_service(timeout_sec=30)
        assert wait_future(enable.call_async(SetBool.Request(data=False))).success
        assert wait_future(enable.call_async(SetBool.Request(data=True))).success
        api.transition(['speech_recognition'], 'activate')
        served = Goal(client, wait=60.0)
        assert served.handle.accepted
        wait_until(lambda: served.feedback == ['waiting'], 10, 'the goal to be waiting')
        api.transition(['speech_recognition'], 'deactivate')
        assert served.result(timeout=10).status == GoalStatus.STATUS_ABORTED
        log = assert_clean_stop(process)
    finally:
        client.destroy()
        graph.destroy_client(enable)
        if process.running():
            process.kill()
    assert 'goal rejected: the node is inactive, not active' in log, log
    assert 'goal aborted (status was waiting): the node is deactivated' in log, log
