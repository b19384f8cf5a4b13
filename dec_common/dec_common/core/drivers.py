"""The robot's drivers in a launch: which the stack starts, and how its nodes reach those it
does not (without launch imports; tested).

The stack starts realsense2_camera for `camera: realsense` (640x480 at 15 fps, depth aligned
to colour and synchronised, best-effort images; the node `camera` in the root namespace gives
/camera/color/image_raw, ...) and naoqi_driver for Pepper's cameras and for its microphones,
whichever camera is used, when the robot's address is given (its topics in the namespace
naoqi_driver: /naoqi_driver/audio, ...). Those are the topics the nodes read by default.

A driver started by the user as its own README says publishes elsewhere, and the one launch
argument `driver_layout:=readme` remaps the nodes' inputs to it, for each driver the stack
does not start itself.
"""

from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Tuple

from dec_common.core.launch_support import NAOQI_PORT, NodeLaunch

DRIVER_LAYOUTS = ('stack', 'readme')
# naoqi_driver's own default (its launch/naoqi_driver.launch.py): no password, no TLS
NO_PASSWORD = 'no_password'

# The topics of each driver started as its README says, by the topic the nodes read.
README_TOPICS: Dict[str, Dict[str, str]] = {
    # `ros2 launch realsense2_camera rs_launch.py align_depth.enable:=true`: camera_namespace
    # and camera_name both 'camera' (rs_launch.py:24-25), topics '~/<stream>/image_raw'
    # (rs_node_setup.cpp:242,264), realsense-ros 4.55.1 and later
    'realsense': {
        '/camera/color/image_raw': '/camera/camera/color/image_raw',
        '/camera/color/image_raw/compressed': '/camera/camera/color/image_raw/compressed',
        '/camera/color/camera_info': '/camera/camera/color/camera_info',
        '/camera/aligned_depth_to_color/image_raw':
            '/camera/camera/aligned_depth_to_color/image_raw',
        '/camera/aligned_depth_to_color/image_raw/compressedDepth':
            '/camera/camera/aligned_depth_to_color/image_raw/compressedDepth',
    },
    # `ros2 launch naoqi_driver naoqi_driver.launch.py nao_ip:=<robot>`: the launch file
    # declares `namespace` but never passes it to the node (launch/naoqi_driver.launch.py),
    # and the topics are relative (naoqi_driver.cpp:747,774,878): they sit under /
    'naoqi': {
        '/naoqi_driver/audio': '/audio',
        '/naoqi_driver/camera/front/image_raw': '/camera/front/image_raw',
        '/naoqi_driver/camera/front/image_raw/compressed': '/camera/front/image_raw/compressed',
        '/naoqi_driver/camera/front/camera_info': '/camera/front/camera_info',
        '/naoqi_driver/camera/depth/image_raw': '/camera/depth/image_raw',
        '/naoqi_driver/camera/depth/camera_info': '/camera/depth/camera_info',
    },
}


@dataclass(frozen=True)
class RobotConnection:
    """How naoqi_driver reaches Pepper; `ip` empty when no address was given."""
    ip: str = ''
    port: int = NAOQI_PORT
    network_interface: str = 'eth0'
    password: str = NO_PASSWORD      # NAOqi 2.9 and later need one (naoqi_driver2 README)


def robot_connection(arguments: Mapping[str, str]) -> RobotConnection:
    """From the launch arguments robot_ip, robot_port, network_interface and password;
    ValueError names a bad one."""
    port = str(arguments['robot_port']).strip()
    if not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"launch argument 'robot_port' must be a port number, not {port!r}")
    return RobotConnection(arguments['robot_ip'].strip(), int(port),
                           arguments['network_interface'], arguments['password'])


@dataclass(frozen=True)
class DriverPlan:
    drivers: Tuple[NodeLaunch, ...]               # to start before the stack's nodes
    remappings: Tuple[Tuple[str, str], ...]       # for every stack node


def realsense_driver() -> NodeLaunch:
    return NodeLaunch('realsense2_camera', 'realsense2_camera_node', 'camera', parameters=({
        'enable_color': True, 'enable_depth': True,
        'rgb_camera.color_profile': '640x480x15',
        'depth_module.depth_profile': '640x480x15',
        'align_depth.enable': True,
        'enable_sync': True,
        'color_qos': 'SENSOR_DATA', 'depth_qos': 'SENSOR_DATA',
    },))


def naoqi_driver(robot: RobotConnection) -> NodeLaunch:
    # the parameters naoqi_driver's own launch file gives its node
    return NodeLaunch('naoqi_driver', 'naoqi_driver_node', 'naoqi_driver',
                      namespace='naoqi_driver', parameters=({
                          'nao_ip': robot.ip, 'nao_port': int(robot.port),
                          'password': robot.password,
                          'network_interface': robot.network_interface,
                      },))


# what to install for each driver the launch starts, and how to do without
DRIVER_PACKAGES = {
    'realsense2_camera': ('ros-humble-realsense2-camera', 'launch_camera:=false'),
    'naoqi_driver': ('ros-humble-naoqi-driver', 'launch_camera:=false, and no robot_ip'),
}


def missing_driver(package: str) -> str:
    """The start-up error for a driver package that is not installed."""
    install, without = DRIVER_PACKAGES[package]
    return (f'the launch starts {package}, which is not installed (sudo apt install '
            f'{install}); or start the driver yourself and launch with {without} '
            f'(driver_layout:=readme when started as its README says)')


def driver_plan(camera: Optional[str], launch_camera: bool, audio: bool,
                robot: RobotConnection = RobotConnection(),
                layout: str = 'stack') -> DriverPlan:
    """The drivers to start and the remappings of the stack's nodes.

    `camera` is the vision nodes' camera (None without vision nodes), `audio` whether speech
    nodes run. realsense2_camera starts for `camera: realsense` when `launch_camera`;
    naoqi_driver for `camera: pepper` when `launch_camera` (the robot's address is then
    required), and for the microphones when speech nodes run and the address is given.
    ValueError names a bad launch argument."""
    if layout not in DRIVER_LAYOUTS:
        raise ValueError(f"launch argument 'driver_layout' must be one of "
                         f"{', '.join(DRIVER_LAYOUTS)}, not {layout!r}")
    pepper_camera = launch_camera and camera == 'pepper'
    if pepper_camera and not robot.ip:
        raise ValueError("camera is pepper: give the robot's address with the launch "
                         "argument robot_ip:=<address> (or launch_camera:=false)")
    drivers = {}
    if launch_camera and camera == 'realsense':
        drivers['realsense'] = realsense_driver()
    if pepper_camera or (audio and robot.ip):
        drivers['naoqi'] = naoqi_driver(robot)
    remappings = () if layout == 'stack' else tuple(
        pair for driver, topics in README_TOPICS.items() if driver not in drivers
        for pair in topics.items())
    return DriverPlan(tuple(drivers.values()), remappings)
