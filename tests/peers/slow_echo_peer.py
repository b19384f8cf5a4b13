"""Peer process of test_player: answers each image slowly, like a busy perception node.

Subscribes /camera/color/image_raw with the sensor-data QoS, spends 0.1 s on each image and
publishes a PersonDetection carrying the image's header on /echo.
"""

import sys
import time

from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Image

from dec_common.node_runner import run_node
from dec_interfaces.msg import PersonDetection


class SlowEcho(Node):

    def __init__(self):
        super().__init__('slow_echo')
        self._publisher = self.create_publisher(PersonDetection, '/echo', 10)
        self.create_subscription(Image, '/camera/color/image_raw', self._answer,
                                 qos_profile_sensor_data)

    def _answer(self, image):
        time.sleep(0.1)
        self._publisher.publish(PersonDetection(header=image.header))


if __name__ == '__main__':
    sys.exit(run_node(SlowEcho))
