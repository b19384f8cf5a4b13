"""The audio_recorder node.

Skeleton: it declares and validates its parameters; recording comes with its issue.
"""

from rclpy.node import Node

from dec_common.parameters import declare_parameters
from speech_event.speech_event_parameters import AUDIO_RECORDER_PARAMETERS


class AudioRecorderNode(Node):

    def __init__(self):
        super().__init__('audio_recorder')
        self.config = declare_parameters(self, AUDIO_RECORDER_PARAMETERS)
        self.get_logger().info(
            f'audio_recorder started (audio on {self.config.microphone_topic}); '
            'recording is not implemented yet')
