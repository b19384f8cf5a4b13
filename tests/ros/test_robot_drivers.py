"""The stack against its robot's drivers as their users start them, through Humble's own
`ros2 launch`: doubles of realsense2_camera and naoqi_driver2 (dec_bags.driver_doubles, each
fact cited there) publish the topic graph each driver's own launch file makes, and the stack
answers with person detections, faces, transcripts and azimuths given only the documented
argument (driver_layout:=readme for a driver started as its README says; none for the
stack's layout); without it, its console names the topic the driver publishes and the
argument. A driver that stops and comes back (new publishers, its stamps set back) is picked
up again without restarting the stack."""

import subprocess
import sys
from collections import defaultdict
from contextlib import contextmanager

import pytest

from conftest import RosHarness
from dec_bags.processes import interrupt
from dec_bags.ros_io import RECORDER_QOS, header_stamp_ns, message_class
from face_detection import topics as face_topics
from launch_all.core.nodes import DEFAULT_NODES, NODES
from person_detection import topics as person_topics
from ros2_cli import (Ros2, assert_clean_stop, continuous_speech_params, needs_ros2_tools,
                      ros2_output, wait_until)
from speech_event import topics as speech_topics

pytestmark = needs_ros2_tools

STARTUP_TIMEOUT_S = 120.0
ANSWER_TIMEOUT_S = 90.0
# the spec's outputs, and the stamped messages that carry the same transcripts and azimuths
STAMPED = (person_topics.DATA, face_topics.DATA, speech_topics.UTTERANCE,
           speech_topics.ESTIMATE)
OUTPUTS = STAMPED + (speech_topics.TEXT, speech_topics.AZIMUTH)
RESTART_STAMPS_BACK_S = 100.0
DOUBLE_STOP_TIMEOUT_S = 10.0


@pytest.fixture(scope='module')
def graph():
    harness = RosHarness('robot_drivers_test')
    yield harness.node
    harness.close()


class Outputs:
    """The header stamps of the messages on the stack's outputs (none for the unstamped
    transcript and azimuth topics)."""

    def __init__(self, node, topics=OUTPUTS):
        msgtypes = {topic: msgtype for spec in NODES.values()
                    for topic, msgtype in spec.outputs.items()}
        self.stamps = defaultdict(list)
        self._node = node
        self._subscriptions = [node.create_subscription(
            message_class(msgtypes[topic]), topic,
            lambda cdr, topic=topic: self.stamps[topic].append(
                header_stamp_ns(cdr) if topic in STAMPED else None), RECORDER_QOS, raw=True)
            for topic in topics]
        self.topics = topics

    def wait_all(self, process, what, timeout=ANSWER_TIMEOUT_S, stamped_before_ns=None):
        """A message on each topic; with `stamped_before_ns`, a stamped output counts only
        when its stamp is earlier (the stamps of a driver that was set back)."""
        def answered(topic):
            return any(stamp is None or stamped_before_ns is None or stamp < stamped_before_ns
                       for stamp in self.stamps[topic])
        self.stamps.clear()
        try:
            wait_until(lambda: all(answered(topic) for topic in self.topics), timeout,
                       f'{what}: a message on each of {", ".join(self.topics)}',
                       while_running=process)
        except pytest.fail.Exception as failure:
            received = {topic: (len(stamps), sum(
                stamp is not None and stamped_before_ns is not None
                and stamp < stamped_before_ns for stamp in stamps))
                for topic, stamps in self.stamps.items()}
            pytest.fail(f'{failure}; received (all, stamped after the restart): {received}')

    def close(self):
        for subscription in self._subscriptions:
            self._node.destroy_subscription(subscription)


class DriverDouble:
    """`python -m dec_bags.driver_doubles <arguments>` as a process of its own, like a
    driver."""

    def __init__(self, directory, *arguments):
        self._directory, self._arguments, self._starts = directory, arguments, 0
        self._popen = None

    def start(self, stamps_back_s: float = 0.0):
        self._starts += 1
        log = open(self._directory / f'{self._arguments[0]}_{self._starts}.log', 'wb')
        self._popen = subprocess.Popen(
            [sys.executable, '-m', 'dec_bags.driver_doubles', *self._arguments,
             '--stamps-back-s', str(stamps_back_s)], stdout=log, stderr=subprocess.STDOUT)
        log.close()
        return self

    def restart(self, stamps_back_s: float) -> None:
        """Stopped, and started again as a new process with its stamps set back."""
        self.close()
        self.start(stamps_back_s)

    def close(self) -> None:
        interrupt(self._popen, DOUBLE_STOP_TIMEOUT_S)


@contextmanager
def closing(process, doubles, outputs=None):
    """The launch, the doubles and the output subscriptions ended, whatever happens."""
    try:
        yield
    finally:
        if outputs is not None:
            outputs.close()
        for double in doubles:
            double.close()
        if process.running():
            process.kill()


def stack(tmp_path, *arguments, nodes=DEFAULT_NODES):
    return Ros2(['launch', 'launch_all', 'launch_all.launch.py', 'launch_camera:=false',
                 f'nodes:={",".join(nodes)}',
                 f'speech_params:={continuous_speech_params(tmp_path)}', *arguments],
                tmp_path / 'launch.log')


# (doubles, the stack's launch arguments, a line its log must have)
CONFIGURATIONS = {
    # as the stack's own launch starts them (launch_camera:=true, robot_ip given)
    'realsense_stack+naoqi_stack': (
        [('realsense',), ('naoqi', '--no-camera')], ['camera:=realsense'], None),
    'rs_launch_aligned+naoqi_readme': (
        [('realsense', '--layout', 'readme'), ('naoqi', '--layout', 'readme', '--no-camera')],
        ['camera:=realsense', 'driver_layout:=readme'], None),
    'pepper_readme_stereo_map_0_2_1_4_170ms': (
        [('naoqi', '--layout', 'readme', '--channel-map', '0,2,1,4', '--buffer-samples',
          '8192', '--stereo')],
        ['camera:=pepper', 'driver_layout:=readme'],
        'depth 640x360 mapped onto colour 320x240: through both camera_infos'),
    'pepper_stack_xtion': ([('naoqi',)], ['camera:=pepper'], None),
}


@pytest.mark.parametrize('configuration', CONFIGURATIONS)
def test_the_stack_answers_each_driver_configuration_and_a_restarted_driver(
        graph, tmp_path, configuration):
    drivers, arguments, said = CONFIGURATIONS[configuration]
    doubles = [DriverDouble(tmp_path, *driver).start() for driver in drivers]
    outputs = Outputs(graph)
    process = stack(tmp_path, *arguments)
    with closing(process, doubles, outputs):
        # (the nodes' inputs are remapped: answers, not default subscriptions, show them up)
        outputs.wait_all(process, configuration, STARTUP_TIMEOUT_S + ANSWER_TIMEOUT_S)
        # answers to the restarted drivers' own messages, not to ones in flight before
        restarted_ns = graph.get_clock().now().nanoseconds
        for double in doubles:
            double.restart(RESTART_STAMPS_BACK_S)
        outputs.wait_all(process, f'{configuration} after the drivers restarted',
                         stamped_before_ns=restarted_ns - round(RESTART_STAMPS_BACK_S / 2 * 1e9))
        log = assert_clean_stop(process, timeout=60)
    if said:
        assert said in log, log[-3000:]


def test_without_the_argument_the_console_names_the_drivers_topic_and_the_argument(tmp_path):
    """rs_launch.py without alignment and naoqi_driver by its README; the stack as its
    defaults (the stack's own driver layout)."""
    doubles = [DriverDouble(tmp_path, 'realsense', '--layout', 'readme', '--unaligned').start(),
               DriverDouble(tmp_path, 'naoqi', '--layout', 'readme', '--no-camera').start()]
    process = stack(tmp_path, 'camera:=realsense',
                    nodes=('person_detection', 'speech_localization'))
    expected = (
        'no colour image on /camera/color/image_raw for 5 s; ',
        '/camera/camera/color/image_raw is where its driver publishes it when started as its '
        'README says: launch with driver_layout:=readme',
        'no audio on /naoqi_driver/audio for 5 s; /audio carries '
        'naoqi_bridge_msgs/msg/AudioBuffer: /audio is where its driver publishes it when '
        'started as its README says: launch with driver_layout:=readme, or set '
        'microphone_topic')
    with closing(process, doubles):
        wait_until(lambda: all(line in process.log() for line in expected), STARTUP_TIMEOUT_S,
                   'the warnings naming the drivers\' topics', while_running=process)
        assert_clean_stop(process, timeout=60)


def test_unaligned_realsense_is_named_and_colour_is_processed_alone(graph, tmp_path):
    doubles = [DriverDouble(tmp_path, 'realsense', '--layout', 'readme', '--unaligned').start()]
    outputs = Outputs(graph, (person_topics.DATA,))
    process = stack(tmp_path, 'camera:=realsense', 'driver_layout:=readme',
                    nodes=('person_detection',))
    with closing(process, doubles, outputs):
        wait_until(lambda: 'aligned depth is off (/camera/camera/depth/image_rect_raw is '
                           'published): start the RealSense with align_depth.enable:=true'
                   in process.log(), STARTUP_TIMEOUT_S, 'the alignment warning',
                   while_running=process)
        outputs.wait_all(process, 'colour frames without depth',
                         STARTUP_TIMEOUT_S + ANSWER_TIMEOUT_S)
        assert_clean_stop(process, timeout=60)


@pytest.mark.parametrize('arguments, package', [
    (['camera:=pepper', 'robot_ip:=127.0.0.1', 'nodes:=person_detection'], 'naoqi_driver'),
    (['camera:=realsense', 'nodes:=speech_localization', 'robot_ip:=127.0.0.1'],
     'naoqi_driver'),
    (['camera:=realsense', 'nodes:=person_detection'], 'realsense2_camera')])
def test_a_driver_the_launch_would_start_but_is_not_installed_is_named_with_the_way_out(
        arguments, package):
    """Neither driver is installed here: the launch fails before starting anything, naming
    the package to install and the arguments that do without it."""
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix
    try:
        get_package_prefix(package)
        pytest.skip(f'{package} is installed here: the launch would start the real driver')
    except PackageNotFoundError:
        pass
    result = ros2_output(['launch', 'launch_all', 'launch_all.launch.py', *arguments],
                         timeout=60)
    assert result.returncode != 0
    assert f'the launch starts {package}, which is not installed' in result.stdout + \
        result.stderr, result.stdout[-2000:] + result.stderr[-2000:]
