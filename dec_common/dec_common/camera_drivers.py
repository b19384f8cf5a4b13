"""The camera driver a vision launch file starts for each `camera` value, as plain data.

Launch files cannot run where ROS comes from pip, so what they decide lives here, without
launch imports, and is tested; a launch file only turns `NodeLaunch`es into launch_ros Nodes.
realsense: realsense2_camera at 640x480, 15 fps, depth aligned to colour and synchronised,
best-effort images (the topics /camera/...). pepper: naoqi_driver (the topics
/naoqi_driver/...), whose robot address is the launch file's to give. Any other camera value
starts no driver: the data come from a replayed bag.
"""

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple, Union

NAOQI_PORT = 9559


@dataclass(frozen=True)
class NodeLaunch:
    package: str
    executable: str
    name: str
    namespace: str = ''
    # parameter files and dictionaries, later ones overriding earlier ones
    parameters: Tuple[Union[str, Dict[str, object]], ...] = field(default_factory=tuple)


def parse_flag(name: str, text: str) -> bool:
    """A launch argument's 'true' / 'false'; ValueError naming the argument otherwise."""
    value = str(text).strip().lower()
    if value not in ('true', 'false'):
        raise ValueError(f"launch argument '{name}' must be true or false, not {text!r}")
    return value == 'true'


def camera_driver(camera: str, robot_ip: str = '', robot_port: int = NAOQI_PORT,
                  network_interface: str = 'eth0') -> Optional[NodeLaunch]:
    """The driver for `camera`, None when the data come from a bag."""
    if camera == 'realsense':
        # topics private to the node: node 'camera' in the root namespace gives
        # /camera/color/image_raw, /camera/aligned_depth_to_color/image_raw, ...
        return NodeLaunch('realsense2_camera', 'realsense2_camera_node', 'camera', parameters=({
            'enable_color': True, 'enable_depth': True,
            'rgb_camera.color_profile': '640x480x15',
            'depth_module.depth_profile': '640x480x15',
            'align_depth.enable': True,
            'enable_sync': True,
            'color_qos': 'SENSOR_DATA', 'depth_qos': 'SENSOR_DATA',
        },))
    if camera == 'pepper':
        if not robot_ip:
            raise ValueError("camera is pepper: give the robot's address with the launch "
                             "argument robot_ip:=<address> (or launch_camera:=false)")
        # topics relative to the namespace: /naoqi_driver/camera/front/image_raw, ...
        return NodeLaunch('naoqi_driver', 'naoqi_driver_node', 'naoqi_driver',
                          namespace='naoqi_driver', parameters=({
                              'nao_ip': robot_ip, 'nao_port': int(robot_port),
                              'network_interface': network_interface,
                          },))
    return None
