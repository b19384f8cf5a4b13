"""The speech_recognition node.

Skeleton: it declares and validates its parameters; speech recognition comes with its issue.
"""

from rclpy.node import Node

from dec_common.parameters import declare_parameters
from speech_event.speech_event_parameters import SPEECH_RECOGNITION_PARAMETERS


class SpeechRecognitionNode(Node):

    def __init__(self):
        super().__init__('speech_recognition')
        self.config = declare_parameters(self, SPEECH_RECOGNITION_PARAMETERS)
        self.get_logger().info(
            f'speech_recognition started (audio on {self.config.microphone_topic}); '
            'speech recognition is not implemented yet')
