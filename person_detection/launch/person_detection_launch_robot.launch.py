"""person_detection on the robot (ROS 2 installs only), after the camera driver.

    ros2 launch person_detection person_detection_launch_robot.launch.py \
        [params_file:=<yaml>] [launch_camera:=true|false] [robot_ip:=<Pepper's address>]
        [autostart:=false]

The `camera` value of the params file picks the driver (dec_common.core.launch_support): the
RealSense driver, naoqi_driver for Pepper, or none for any other value (bag replay).
person_detection is restarted after a crash, not after a start-up failure
(dec_common.launch_actions).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration

from dec_common.core.launch_support import (NAOQI_PORT, NodeLaunch, camera_driver, configured,
                                       fastdds_profile)
from dec_common.launch_actions import (autostart_argument, node_action, respawning_node,
                                       ros2_daemon_start)


def _nodes(context):
    params_file = LaunchConfiguration('params_file').perform(context)
    actions = []
    if LaunchConfiguration('launch_camera').perform(context).lower() == 'true':
        camera = configured([params_file], 'person_detection', 'camera') or 'realsense'
        driver = camera_driver(camera,
                               LaunchConfiguration('robot_ip').perform(context),
                               int(LaunchConfiguration('robot_port').perform(context)),
                               LaunchConfiguration('network_interface').perform(context))
        if driver is not None:
            actions.append(node_action(driver))
    return actions + respawning_node(NodeLaunch('person_detection', 'person_detection',
                                                'person_detection', parameters=(params_file,)))


def generate_launch_description():
    share = get_package_share_directory('person_detection')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=os.path.join(
            share, 'config', 'person_detection_configuration.yaml')),
        DeclareLaunchArgument('launch_camera', default_value='true',
                              description='start the camera driver (false for bag replay)'),
        DeclareLaunchArgument('robot_ip', default_value='',
                              description="Pepper's address (camera: pepper)"),
        DeclareLaunchArgument('robot_port', default_value=str(NAOQI_PORT)),
        DeclareLaunchArgument('network_interface', default_value='eth0'),
        SetEnvironmentVariable('FASTDDS_DEFAULT_PROFILES_FILE', fastdds_profile(
            get_package_share_directory('dec_common'))),
        autostart_argument(),
        OpaqueFunction(function=_nodes),
    ] + ros2_daemon_start())
