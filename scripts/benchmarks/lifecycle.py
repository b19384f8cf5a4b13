"""Each node's CPU active against inactive, and how fast it answers after `activate` against a
cold start, with its input flowing all the time.

    scripts/bench lifecycle [--seconds 10] [--fps 15] [--nodes a,b,...]

The input: the vision nodes get the still_people scene at `fps` (640x480 RGB-D, stamped
now), the audio nodes Pepper's four microphones in real time (a sentence from the left in the
recorded fan noise, looped), speaker_matching and ros4hri_bridge person tracks at `fps`. Each
node runs as its own process with its packaged configuration (speech_recognition in
continuous mode), started with autostart false, then configured and activated through its
lifecycle services; face_detection without person tracks (requirePersonDetection false,
as no person_detection runs beside it). Per node:
  - `cpu_active_percent`, `cpu_inactive_percent`: its CPU over `seconds` (100 = one core);
  - `activate_to_first_output_s`: from the activate request to its first output message
    (speech_localization answers only when the looped sentence is heard, so up to its
    length more);
  - `cold_start_to_first_output_s`: the same node started afresh (autostart true) until its
    first output: what a deactivated node saves against a restart.
audio_recorder has no output topic: its times are null.
Prints one JSON line.
"""

import argparse
import array
import json
import os
import threading
import time
from pathlib import Path

import numpy as np
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from naoqi_bridge_msgs.msg import AudioBuffer

from benchmarks.vision_stack import cpu_seconds
from dec_bags import audio_scene
from dec_bags.camera_feed import CameraFeed
from dec_bags.processes import default_params_file, start_node, stop_node
from dec_bags.ros_io import message_class, spun_node
from dec_common.detections_qos import DETECTIONS_QOS
from dec_interfaces.msg import PersonDetection, Utterance
from geometry_msgs.msg import Point
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics
from speech_event import topics as speech_topics

STACK = ('person_detection', 'face_detection', 'speech_recognition', 'speech_localization',
         'audio_recorder', 'speaker_matching', 'ros4hri_bridge')
START_TIMEOUT_S = 120.0
ANSWER_TIMEOUT_S = 30.0


class Inputs:
    """Every node's input, sent on threads of their own until closed; person tracks and
    utterances only when asked (the vision nodes must not get made-up tracks)."""

    def __init__(self, node, fps):
        self._stop = threading.Event()
        camera = CameraFeed(node, start=False)
        audio, _truth = audio_scene.synthesize(audio_scene.AudioScenario(
            4.0, [audio_scene.Utterance('please follow me', 0.5, 90.0)]), 0)
        chunks = [array.array('h', chunk.astype(np.int16).tobytes())
                  for chunk in audio_scene.naoqi_chunks(audio)]
        microphones = node.create_publisher(AudioBuffer, speech_topics.MICROPHONE, 50)
        self._node, self._track_publishers = node, None

        def audio_message(index):
            msg = AudioBuffer(frequency=audio_scene.FS, channel_map=audio_scene.CHANNEL_MAP)
            msg.header.stamp = node.get_clock().now().to_msg()
            msg.data = chunks[index % len(chunks)]
            microphones.publish(msg)

        def track_message(index):
            publishers = self._track_publishers
            if publishers is None:
                return
            persons, utterances = publishers
            msg = PersonDetection()
            msg.header.stamp = node.get_clock().now().to_msg()
            msg.person_label_id, msg.class_names, msg.class_ids = ['1'], ['person'], [0]
            msg.confidences, msg.width, msg.height = [0.9], [80.0], [200.0]
            msg.centroids, msg.positions = [Point(x=320.0, y=240.0, z=2.0)], [Point(z=2.0)]
            persons.publish(msg)
            if index % round(fps) == 0:    # an utterance a second
                said = Utterance(text='hello pepper', start=msg.header.stamp,
                                 end=msg.header.stamp)
                said.header.stamp = msg.header.stamp
                utterances.publish(said)

        period = audio_scene.CHUNK_SAMPLES / audio_scene.FS
        self._threads = [
            threading.Thread(target=self._every, args=(period_s, send), daemon=True)
            for period_s, send in ((1 / fps, lambda _index: camera.publish_frame()),
                                   (period, audio_message), (1 / fps, track_message))]
        for thread in self._threads:
            thread.start()

    def send_tracks(self, wanted: bool) -> None:
        """Person tracks and utterances on or off; off, no publisher of them is left in the
        graph (face_detection would wait for its frames' person answers)."""
        if wanted and self._track_publishers is None:
            self._track_publishers = (
                self._node.create_publisher(PersonDetection, person_topics.DATA,
                                            DETECTIONS_QOS),
                self._node.create_publisher(Utterance, speech_topics.UTTERANCE, 10))
        elif not wanted and self._track_publishers is not None:
            publishers, self._track_publishers = self._track_publishers, None
            time.sleep(0.1)   # a send in progress ends first
            for publisher in publishers:
                self._node.destroy_publisher(publisher)

    def _every(self, period_s, send):
        started, index = time.monotonic(), 0
        while not self._stop.wait(max(0.0, started + index * period_s - time.monotonic())):
            send(index)
            index += 1

    def close(self):
        self._stop.set()
        for thread in self._threads:
            thread.join(5)


class FirstOutput:
    """When the node's first output message (not /diagnostics) came after `arm()`."""

    def __init__(self, node, name):
        self._event = threading.Event()
        self.at = None
        self._subscriptions = [
            node.create_subscription(message_class(msgtype), topic, self._arrived,
                                     DETECTIONS_QOS if topic in (person_topics.DATA,) else 10)
            for topic, msgtype in NODES[name].outputs.items() if topic != '/diagnostics']
        self._node = node

    def arm(self):
        self.at = None
        self._event.clear()

    def _arrived(self, _msg):
        if not self._event.is_set():
            self.at = time.monotonic()
            self._event.set()

    def wait(self, timeout):
        return self._event.wait(timeout)

    def close(self):
        for subscription in self._subscriptions:
            self._node.destroy_subscription(subscription)


def change_state(node, name, transition_id, timeout=START_TIMEOUT_S):
    client = node.create_client(ChangeState, f'/{name}/change_state')
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            raise SystemExit(f'{name}: no lifecycle service within {timeout:g} s')
        future = client.call_async(ChangeState.Request(transition=Transition(id=transition_id)))
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.005)
        if not (future.done() and future.result().success):
            raise SystemExit(f'{name}: transition {transition_id} failed')
    finally:
        node.destroy_client(client)


def cpu_over(pid, seconds):
    start, began = cpu_seconds(pid), time.monotonic()
    time.sleep(seconds)
    return round((cpu_seconds(pid) - start) / (time.monotonic() - began) * 100, 1)


def params_files(name, directory):
    overrides = {'speech_recognition': 'action_server: false',
                 'face_detection': 'requirePersonDetection: false',
                 'audio_recorder': f'output_prefix: {directory}/recording'}.get(name)
    if overrides is None:
        return [default_params_file(NODES[name])]
    path = directory / f'{name}.yaml'
    path.write_text(f'/**:\n  ros__parameters:\n    {overrides}\n')
    return [default_params_file(NODES[name]), path]


def measure(node, name, seconds, directory):
    first = FirstOutput(node, name)
    managed = start_node(NODES[name], params_files(name, directory), directory,
                         extra_args=['-p', 'autostart:=false'])
    try:
        change_state(node, name, Transition.TRANSITION_CONFIGURE)
        first.arm()
        requested = time.monotonic()
        change_state(node, name, Transition.TRANSITION_ACTIVATE)
        answered = first.wait(ANSWER_TIMEOUT_S)
        result = {'activate_to_first_output_s':
                  round(first.at - requested, 3) if answered else None}
        result['cpu_active_percent'] = cpu_over(managed.popen.pid, seconds)
        change_state(node, name, Transition.TRANSITION_DEACTIVATE)
        result['cpu_inactive_percent'] = cpu_over(managed.popen.pid, seconds)
    finally:
        stop_node(managed)
    first.arm()
    started = time.monotonic()
    cold = start_node(NODES[name], params_files(name, directory), directory)
    try:
        answered = first.wait(START_TIMEOUT_S)
        result['cold_start_to_first_output_s'] = round(first.at - started, 3) if answered \
            else None
    finally:
        stop_node(cold)
        first.close()
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--fps', type=float, default=15.0)
    parser.add_argument('--nodes', default=','.join(STACK))
    args = parser.parse_args(argv)
    directory = Path('/tmp/lifecycle_benchmark')
    directory.mkdir(parents=True, exist_ok=True)
    result = {'benchmark': 'lifecycle', 'fps': args.fps, 'seconds': args.seconds,
              'cpu_count': os.cpu_count(), 'nodes': {}}
    with spun_node('lifecycle_benchmark') as node:
        inputs = Inputs(node, args.fps)
        try:
            for name in args.nodes.split(','):
                inputs.send_tracks(name in ('speaker_matching', 'ros4hri_bridge'))
                result['nodes'][name] = measure(node, name, args.seconds, directory)
        finally:
            inputs.close()
    print(json.dumps(result))


if __name__ == '__main__':
    main()
