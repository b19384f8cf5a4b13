"""ros4hri_bridge beside a running stack (ROS 2 installs only): the stack's faces and
person tracks as REP-155 topics under /humans.

    ros2 launch hri_bridge hri_bridge_launch.launch.py [params_file:=<yaml>] [autostart:=false]

It only reads /personDetection/data, /faceDetection/data and the colour CameraInfo; start
person_detection and face_detection separately (face_detection's launch file starts both).
Restarted after a crash, not after a start-up failure (dec_common.launch_actions).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration

from dec_common.core.launch_support import NodeLaunch, fastdds_profile
from dec_common.launch_actions import autostart_argument, respawning_node, ros2_daemon_start


def _nodes(context):
    params_file = LaunchConfiguration('params_file').perform(context)
    return respawning_node(NodeLaunch('hri_bridge', 'ros4hri_bridge', 'ros4hri_bridge',
                                      parameters=(params_file,)))


def generate_launch_description():
    share = get_package_share_directory('hri_bridge')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=os.path.join(
            share, 'config', 'hri_bridge_configuration.yaml'),
            description='ros4hri_bridge parameters (YAML)'),
        SetEnvironmentVariable('FASTDDS_DEFAULT_PROFILES_FILE', fastdds_profile(
            get_package_share_directory('dec_common'))),
        autostart_argument(),
        OpaqueFunction(function=_nodes),
    ] + ros2_daemon_start())
