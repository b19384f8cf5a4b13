"""The face_detection node.

Skeleton: it declares and validates its parameters; face detection, head pose and
association come with the face detection issue.
"""

from rclpy.node import Node

from dec_common.parameters import declare_parameters
from face_detection.face_detection_parameters import PARAMETERS


class FaceDetectionNode(Node):

    def __init__(self):
        super().__init__('face_detection')
        self.config = declare_parameters(self, PARAMETERS)
        self.get_logger().info(
            f'face_detection started (camera={self.config.camera}); '
            'face detection is not implemented yet')
