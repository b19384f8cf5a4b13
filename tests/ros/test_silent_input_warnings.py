"""A node listening where nothing is published says so on the console, naming what the graph
carries instead: naoqi_driver2 started as its README says publishes /audio (its launch file
never passes its namespace to the node: launch/naoqi_driver.launch.py), rs_launch.py gives
/camera/camera/... (camera_namespace and camera_name both default to camera) and aligned
depth only with align_depth.enable:=true (rs_launch.py). Once the input comes, one line
says so; a remapping onto the driver's topic is heard without a warning."""

import signal

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Image

from audio_signals import CHANNEL_MAP, CHUNK, FS, incoherent_noise, interleave
from conftest import log_text, wait_for
from dec_bags.processes import default_params_file, executable_path
from launch_all.core.nodes import NODES
from speech_event import topics as speech_topics

LOCALIZATION = NODES['speech_localization']
PERSONS = NODES['person_detection']
AUDIO_WARNING = ('no audio on /naoqi_driver/audio for {} s; /audio carries '
                 'naoqi_bridge_msgs/msg/AudioBuffer: /audio is where its driver publishes it '
                 'when started as its README says: launch with driver_layout:=readme, or set '
                 'microphone_topic')


class _AudioDriver:
    """Noise chunks on `topic`, as naoqi_driver2 publishes them (48 kHz, 4 channels
    interleaved, its channel_map), every 0.1 s from a timer of the test's node."""

    def __init__(self, ros, topic):
        from naoqi_bridge_msgs.msg import AudioBuffer
        self._publisher = ros.node.create_publisher(AudioBuffer, topic, 10)
        data = interleave(incoherent_noise(CHUNK)).tolist()
        self._message = AudioBuffer(frequency=FS, channel_map=list(CHANNEL_MAP), data=data)
        self._node = ros.node
        self._timer = ros.node.create_timer(0.1, self._send)

    def _send(self):
        self._message.header.stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(self._message)

    def close(self):
        self._node.destroy_timer(self._timer)
        self._node.destroy_publisher(self._publisher)


def _localization(process_runner, *ros_args, name='speech_localization'):
    return process_runner([executable_path(LOCALIZATION), '--ros-args', '--params-file',
                           default_params_file(LOCALIZATION), *ros_args], name=name)


def _stop(process):
    assert process.poll() is None, log_text(process)
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=15) == 0, log_text(process)


def test_audio_on_the_drivers_own_topic_is_named_and_its_arrival_said(ros, process_runner):
    wrong = _AudioDriver(ros, '/audio')
    process = _localization(process_runner)
    try:
        warning = wait_for(lambda: process.poll() is not None or next(
            (line for line in log_text(process).splitlines()
             if 'no audio on /naoqi_driver/audio' in line), None), 30, what='the warning')
        assert AUDIO_WARNING.format(5) in warning or AUDIO_WARNING.format(6) in warning, \
            log_text(process)
        right = _AudioDriver(ros, speech_topics.MICROPHONE)
        try:
            wait_for(lambda: 'audio on /naoqi_driver/audio: arriving' in log_text(process),
                     30, what='the line saying the audio came')
        finally:
            right.close()
    finally:
        wrong.close()
    _stop(process)


def test_a_remapping_onto_the_drivers_topic_is_heard_without_a_warning(ros, process_runner):
    reports = []
    ros.node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda array: reports.extend(
            {kv.key: kv.value for kv in status.values} for status in array.status
            if status.name.startswith('speech_localization')), 10)
    driver = _AudioDriver(ros, '/audio')
    process = _localization(process_runner, '-r', '/naoqi_driver/audio:=/audio')
    try:
        def hearing():
            return [r for r in reports if float(r.get('audio messages per second', 0)) > 0]
        # past SILENT_INPUT_S (5 s) of hearing: the watch would have spoken by then
        wait_for(lambda: process.poll() is not None or len(hearing()) >= 7, 40,
                 what='seven reports of audio heard through the remapping')
    finally:
        driver.close()
    assert 'no audio on' not in log_text(process), log_text(process)
    _stop(process)


def test_the_realsense_by_its_readme_is_named_with_the_remap_and_the_alignment(
        ros, process_runner):
    image = Image(height=4, width=4, encoding='rgb8', step=12, data=bytes(48))
    publishers = [ros.node.create_publisher(Image, topic, 5) for topic in (
        '/camera/camera/color/image_raw', '/camera/camera/depth/image_rect_raw')]
    timer = ros.node.create_timer(0.2, lambda: [p.publish(image) for p in publishers])
    process = process_runner([executable_path(PERSONS), '--ros-args', '--params-file',
                              default_params_file(PERSONS), '-p', 'camera:=realsense'],
                             name='person_detection')
    try:
        def warned(text):
            return process.poll() is not None or text in log_text(process)
        wait_for(lambda: warned('aligned depth is off (/camera/camera/depth/image_rect_raw is '
                                'published): start the RealSense with align_depth.enable:=true'),
                 60, what='the alignment warning')
        wait_for(lambda: warned('/camera/camera/color/image_raw, '
                                '/camera/camera/depth/image_rect_raw carry sensor_msgs/msg/Image:'
                                ' /camera/camera/color/image_raw is where its driver publishes it'
                                ' when started as its README says: launch with '
                                'driver_layout:=readme, or remap (--ros-args -r '
                                '/camera/color/image_raw:=/camera/camera/color/image_raw)'), 30,
                 what='the colour warning')
    finally:
        ros.node.destroy_timer(timer)
    _stop(process)
