"""Make ROS unimportable in this Python: what a machine without ROS lacks is rclpy and every
generated message package the nodes use. For the ROS-free test tier (`scripts/test --unit`)
and the test that imports every core module without ROS."""

import importlib.abc
import sys

ROS_ONLY = ('rclpy', 'rcl_interfaces', 'builtin_interfaces', 'std_msgs', 'sensor_msgs',
            'geometry_msgs', 'visualization_msgs', 'diagnostic_msgs', 'action_msgs',
            'std_srvs', 'unique_identifier_msgs', 'dec_interfaces', 'naoqi_bridge_msgs',
            'launch', 'launch_ros', 'rosidl_runtime_py')


class _NoRos(importlib.abc.MetaPathFinder):

    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ROS_ONLY:
            raise ImportError(f'{name} is not available (ROS blocked for the ROS-free tests)')
        return None


def block_ros() -> None:
    """From now on, importing a ROS package raises ImportError (imported ones are dropped)."""
    for name in list(sys.modules):
        if name.split('.')[0] in ROS_ONLY:
            del sys.modules[name]
    if not any(isinstance(finder, _NoRos) for finder in sys.meta_path):
        sys.meta_path.insert(0, _NoRos())
