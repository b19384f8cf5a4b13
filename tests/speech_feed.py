"""Pepper-like audio for the speech_recognition node tests: generated scenes sent as
naoqi AudioBuffers from the test process, paced like the robot's driver, and the node
started as a process with chosen parameters."""

import array
import collections
import os
import subprocess
import threading
import time
from typing import Optional

import numpy as np
import pytest
from naoqi_bridge_msgs.msg import AudioBuffer
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import RosHarness, log_text, wait_for
from dec_bags import audio_scene
from dec_bags.processes import default_params_file, executable_path
from dec_interfaces.action import SpeechRecognition
from launch_all.core.nodes import NODES
from speech_event import topics as speech_topics

TOPIC = speech_topics.MICROPHONE
# Functional tests speak at 20 dB SNR, where tiny.en gets the words reliably whatever the
# segment's exact bounds; accuracy at 10 dB is the replayed set's (and the benchmark's).
CLEAR_SNR_DB = 20.0
MESSAGE_S = audio_scene.CHUNK_SAMPLES / audio_scene.FS
SPEC = NODES['speech_recognition']


@pytest.fixture(scope='module')
def module_ros():
    """conftest's `ros`, shared by a module's tests."""
    harness = RosHarness('speech_recognition_test')
    yield harness
    harness.close()


@pytest.fixture(scope='module')
def module_processes(tmp_path_factory):
    """process_runner (conftest) for a process shared by a module's tests."""
    folder = tmp_path_factory.mktemp('processes')
    started = []

    def start(command, name='process', env=None):
        with open(folder / f'{name}.log', 'wb') as log:
            popen = subprocess.Popen([str(c) for c in command], stdout=log,
                                     stderr=subprocess.STDOUT, start_new_session=True,
                                     env=dict(os.environ, **(env or {})))
        popen.log_path = folder / f'{name}.log'
        started.append(popen)
        return popen

    yield start
    for popen in started:
        if popen.poll() is None:
            popen.kill()
            popen.wait(timeout=10)


def start_node(process_runner, ros, *parameters: str, name='speech_recognition', env=None,
               executable=None):
    """The node as a process with its packaged YAML and `name:=value` overrides, once it
    subscribes to the audio (models loaded); `executable` (a command list) in place of the
    installed one."""
    command = list(executable or [executable_path(SPEC)]) + [
        '--ros-args', '--params-file', default_params_file(SPEC)]
    for parameter in parameters:
        command += ['-p', parameter]
    process = process_runner(command, name=name, env=env)
    wait_for(lambda: process.poll() is not None or _subscribed(ros, TOPIC), 60,
             what=f'speech_recognition to subscribe to {TOPIC}')
    assert process.poll() is None, log_text(process)
    return process


def _subscribed(ros, topic):
    return any(node == 'speech_recognition' for node, _ns in
               _subscriber_nodes(ros, topic))


def _subscriber_nodes(ros, topic):
    return [(info.node_name, info.node_namespace)
            for info in ros.node.get_subscriptions_info_by_topic(topic)]


def scene(text: Optional[str], seconds: float, onset_s: float = 0.5, seed: int = 0,
          snr_db: Optional[float] = 10.0) -> np.ndarray:
    """[4, n] microphone signals: `text` spoken from the front at `onset_s` (or nothing),
    in Pepper's fan noise."""
    utterances = [audio_scene.Utterance(text, onset_s, 0.0)] if text else []
    audio, _truth = audio_scene.synthesize(
        audio_scene.AudioScenario(seconds, utterances, snr_db=snr_db), seed)
    return audio


def spoken_seconds(text: str) -> float:
    return len(audio_scene.speak(text)) / audio_scene.FS


class AudioFeed:
    """Publishes audio like naoqi_driver: 4096-sample messages stamped back to back."""

    def __init__(self, ros, start_ns: int = 1_700_000_000 * 10**9):
        self._publisher = ros.node.create_publisher(
            AudioBuffer, TOPIC, QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self._next_stamp_ns = start_ns
        wait_for(lambda: self._publisher.get_subscription_count() > 0, 30,
                 what='the node to match the audio publisher')

    def send(self, payload: np.ndarray,
             channel_map=tuple(audio_scene.CHANNEL_MAP)) -> None:
        """Publish one message of int16 interleaved samples, stamped after the last one."""
        self._publisher.publish(buffer(payload, self._next_stamp_ns, channel_map=channel_map))
        self._next_stamp_ns += round(MESSAGE_S * 1e9)

    def skip(self, seconds: float) -> None:
        """Leave a hole in the stamps, as dropped messages would."""
        self._next_stamp_ns += round(seconds * 1e9)

    def publish(self, message: AudioBuffer) -> None:
        self._publisher.publish(message)

    def play(self, audio: np.ndarray, speed: float = 1.0,
             channel_map=tuple(audio_scene.CHANNEL_MAP)) -> None:
        """Send `audio` ([4, n], rows in audio_scene.MICROPHONES order) at `speed` times
        real time, the microphones of `channel_map` only; returns when it is all sent."""
        kept = [audio_scene.CHANNEL_MAP.index(channel) for channel in channel_map]
        started = time.monotonic()
        for k, payload in enumerate(audio_scene.naoqi_chunks(audio)):
            delay = started + (k + 1) * MESSAGE_S / speed - time.monotonic()
            if delay > 0:
                time.sleep(delay)    # pacing like the driver, not waiting for a result
            frames = payload.reshape(-1, len(audio_scene.CHANNEL_MAP))
            self.send(frames[:, kept].reshape(-1), channel_map)


class LiveMicrophone:
    """A stream that never stops, as on the robot: fan noise in real time, with utterances
    said into it on demand."""

    def __init__(self, feed: AudioFeed, seed: int = 0):
        self._feed = feed
        self._noise = audio_scene.naoqi_chunks(scene(None, 6.0, seed=seed))
        self._queue = collections.deque()
        self._lock = threading.Lock()
        self._idle = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def say(self, audio: np.ndarray) -> None:
        """Queue `audio` ([4, n]); it is sent in real time after what is queued already."""
        with self._lock:
            self._idle.clear()
            self._queue.extend(audio_scene.naoqi_chunks(audio))

    def clear(self) -> None:
        """Drop what is still queued: the microphone hears only the noise again."""
        with self._lock:
            self._queue.clear()

    def wait_until_said(self, timeout: float = 60.0) -> None:
        assert self._idle.wait(timeout), 'the queued audio was not sent in time'

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def _run(self) -> None:
        due, k = time.monotonic(), 0
        while not self._stop.is_set():
            with self._lock:
                if self._queue:
                    payload = self._queue.popleft()
                else:
                    self._idle.set()
                    payload, k = self._noise[k % len(self._noise)], k + 1
            self._feed.send(payload)
            due += MESSAGE_S
            time.sleep(max(0.0, due - time.monotonic()))


def buffer(payload: np.ndarray, stamp_ns: int, frequency: int = audio_scene.FS,
           channel_map=tuple(audio_scene.CHANNEL_MAP)) -> AudioBuffer:
    message = AudioBuffer()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 10**9)
    message.header.frame_id = 'Head'
    message.frequency = frequency
    message.channel_map = list(channel_map)
    message.data = array.array('h', np.asarray(payload, np.int16).tobytes())
    return message


def wait_future(future, timeout=30):
    """The result of an rclpy future, once it is done (the harness spins elsewhere)."""
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(timeout), 'no answer in time'
    return future.result()


class Goal:
    """A /speech_recognition_action goal, with the feedback statuses as they arrive."""

    def __init__(self, client, wait):
        self.feedback = []
        self.handle = wait_future(client.send_goal_async(
            SpeechRecognition.Goal(wait=wait),
            feedback_callback=lambda f: self.feedback.append(f.feedback.status)))

    def result(self, timeout=30):
        return wait_future(self.handle.get_result_async(), timeout)

    def cancel(self):
        return wait_future(self.handle.cancel_goal_async())
