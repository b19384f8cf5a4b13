"""The person_detection node.

Skeleton: it declares and validates its parameters; detection, tracking and publishing come
with the person detection issue.
"""

from rclpy.node import Node

from dec_common.parameters import declare_parameters
from person_detection.person_detection_parameters import PARAMETERS


class PersonDetectionNode(Node):

    def __init__(self):
        super().__init__('person_detection')
        self.config = declare_parameters(self, PARAMETERS)
        self.get_logger().info(
            f'person_detection started (camera={self.config.camera}); '
            'detection is not implemented yet')
