"""The speech_localization node.

Skeleton: it declares and validates its parameters; localization comes with its issue.
"""

from rclpy.node import Node

from dec_common.parameters import declare_parameters
from speech_event.speech_event_parameters import SPEECH_LOCALIZATION_PARAMETERS


class SpeechLocalizationNode(Node):

    def __init__(self):
        super().__init__('speech_localization')
        self.config = declare_parameters(self, SPEECH_LOCALIZATION_PARAMETERS)
        self.get_logger().info(
            f'speech_localization started (audio on {self.config.microphone_topic}); '
            'localization is not implemented yet')
