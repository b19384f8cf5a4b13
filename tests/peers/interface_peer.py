"""Peer process of test_interfaces: echoes dec_interfaces messages and serves the action.

/rt/<kind>_in -> /rt/<kind>_out unchanged for each message type (person, face, utterance,
sound_direction, speaker); the action
/rt/speech_recognition sends the three feedback states and returns a result derived from the
goal, or, for a goal with wait >= 100, keeps going until it is cancelled.
"""

import sys
import time

from rclpy.action import ActionServer, CancelResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node

from dec_common.node_runner import run_node
from dec_interfaces.action import SpeechRecognition
from dec_interfaces.msg import (FaceDetection, PersonDetection, SoundDirection,
                                SpeakerUtterance, Utterance)

ECHOED = (('person', PersonDetection), ('face', FaceDetection), ('utterance', Utterance),
          ('sound_direction', SoundDirection), ('speaker', SpeakerUtterance))


class InterfacePeer(Node):

    # the action's execute callback runs until cancelled; the cancel needs another thread
    CONCURRENT_CALLBACKS = True

    def __init__(self):
        super().__init__('interface_peer')
        for kind, msg_type in ECHOED:
            publisher = self.create_publisher(msg_type, f'/rt/{kind}_out', 10)
            self.create_subscription(msg_type, f'/rt/{kind}_in',
                                     lambda msg, pub=publisher: pub.publish(msg), 10)
        self._server = ActionServer(
            self, SpeechRecognition, '/rt/speech_recognition', self._execute,
            cancel_callback=lambda _goal: CancelResponse.ACCEPT,
            callback_group=ReentrantCallbackGroup())

    def _execute(self, goal_handle):
        wait = goal_handle.request.wait
        for status in ('waiting', 'speech', 'transcribing'):
            goal_handle.publish_feedback(SpeechRecognition.Feedback(status=status))
            time.sleep(0.05)
        result = SpeechRecognition.Result()
        if wait >= 100.0:
            while not goal_handle.is_cancel_requested:
                goal_handle.publish_feedback(SpeechRecognition.Feedback(status='waiting'))
                time.sleep(0.05)
            goal_handle.canceled()
            return result
        result.transcription = f'waited {wait:.1f} s'
        result.speech_detected = True
        result.audio_duration = 2.0 * wait
        result.transcription_time = 0.25
        goal_handle.succeed()
        return result


if __name__ == '__main__':
    sys.exit(run_node(InterfacePeer))
