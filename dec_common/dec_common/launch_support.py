"""What the robot launch files decide, as plain functions that can be tested without ROS 2
launch (which exists only on machines with a ROS install).

Which camera driver to start for the `camera` parameter of a node's YAML file, with which
settings, and the environment the nodes need.
"""

import os
from dataclasses import dataclass, field
from typing import Dict, Optional

import yaml


@dataclass(frozen=True)
class DriverSpec:
    """A camera driver node to launch."""

    package: str
    executable: str
    name: str
    namespace: str = ''
    parameters: Dict[str, object] = field(default_factory=dict)


def camera_from_params(params_file: str, node_name: str) -> str:
    """The `camera` parameter of `node_name` in a --params-file YAML ('realsense' if unset)."""
    with open(params_file) as stream:
        content = yaml.safe_load(stream) or {}
    for key in (node_name, f'/{node_name}', '/**'):
        camera = (content.get(key) or {}).get('ros__parameters', {}).get('camera')
        if camera is not None:
            return str(camera)
    return 'realsense'


def camera_driver(camera: str, robot_ip: str = '', robot_port: int = 9559,
                  network_interface: str = 'eth0') -> Optional[DriverSpec]:
    """The driver for `camera`, or None for any other value (data replayed from a bag).

    RealSense: 640x480 colour and depth at 15 fps, depth aligned to colour, synchronised
    frames, best-effort (sensor-data) image QoS; node 'camera' in the root namespace, so the
    topics are /camera/color/image_raw and /camera/aligned_depth_to_color/image_raw.
    Pepper: naoqi_driver, connected to the robot given by the launch arguments (nothing
    about the robot is baked in here).
    """
    if camera == 'realsense':
        return DriverSpec('realsense2_camera', 'realsense2_camera_node', 'camera', parameters={
            'rgb_camera.color_profile': '640x480x15',
            'depth_module.depth_profile': '640x480x15',
            'align_depth.enable': True,
            'enable_sync': True,
            'rgb_camera.color_qos': 'SENSOR_DATA',
            'depth_module.depth_qos': 'SENSOR_DATA',
        })
    if camera == 'pepper':
        if not robot_ip:
            raise ValueError("camera 'pepper' needs the robot's address: launch with "
                             "robot_ip:=<address of Pepper>")
        return DriverSpec('naoqi_driver', 'naoqi_driver_node', 'naoqi_driver', parameters={
            'nao_ip': robot_ip, 'nao_port': int(robot_port),
            'network_interface': network_interface,
        })
    return None


def fastdds_profile(share_dir: str) -> str:
    """FASTDDS_DEFAULT_PROFILES_FILE for the nodes: the user's, else the workspace's profile
    with shared-memory segments large enough for camera images."""
    return os.environ.get('FASTDDS_DEFAULT_PROFILES_FILE',
                          os.path.join(share_dir, 'config', 'fastdds_profile.xml'))
