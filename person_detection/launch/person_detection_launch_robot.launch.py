"""person_detection on the robot (ROS 2 installs only), after the camera driver.

    ros2 launch person_detection person_detection_launch_robot.launch.py \
        [params_file:=<yaml>] [launch_camera:=true|false] [robot_ip:=<Pepper's address>]
        [password:=<NAOqi 2.9+>] [driver_layout:=stack|readme] [autostart:=false]

The `camera` value of the params file picks the driver (dec_common.core.drivers): the
RealSense driver, naoqi_driver for Pepper, or none for any other value (bag replay).
person_detection is restarted after a crash, not after a start-up failure
(dec_common.launch_actions).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration

from dec_common.core.drivers import driver_plan
from dec_common.core.launch_support import NodeLaunch, configured, fastdds_profile, parse_flag
from dec_common.launch_actions import (autostart_argument, driver_arguments, driver_layout,
                                       node_action, respawning_node, robot_connection,
                                       ros2_daemon_start)


def _nodes(context):
    params_file = LaunchConfiguration('params_file').perform(context)
    camera = configured([params_file], 'person_detection', 'camera') or 'realsense'
    plan = driver_plan(camera, parse_flag('launch_camera',
                                          LaunchConfiguration('launch_camera').perform(context)),
                       False, robot_connection(context), driver_layout(context))
    return [node_action(driver) for driver in plan.drivers] + respawning_node(NodeLaunch(
        'person_detection', 'person_detection', 'person_detection', parameters=(params_file,),
        remappings=plan.remappings))


def generate_launch_description():
    share = get_package_share_directory('person_detection')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=os.path.join(
            share, 'config', 'person_detection_configuration.yaml')),
        DeclareLaunchArgument('launch_camera', default_value='true',
                              description='start the camera driver (false for bag replay)'),
        *driver_arguments(),
        SetEnvironmentVariable('FASTDDS_DEFAULT_PROFILES_FILE', fastdds_profile(
            get_package_share_directory('dec_common'))),
        autostart_argument(),
        OpaqueFunction(function=_nodes),
    ] + ros2_daemon_start())
