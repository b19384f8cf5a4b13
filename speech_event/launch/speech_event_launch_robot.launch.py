"""Start speech_recognition and speech_localization on one audio stream (ROS 2 installs only).

    ros2 launch speech_event speech_event_launch_robot.launch.py [params_file:=<yaml>]
        [autostart:=false]

The audio_recorder is a data-collection tool and is not started here (spec D4.3.2). Both
nodes are restarted after a crash, not after a start-up failure (dec_common.launch_actions).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from dec_common.core.launch_support import NodeLaunch
from dec_common.launch_actions import autostart_argument, respawning_node, ros2_daemon_start

NODES = ('speech_recognition', 'speech_localization')


def _nodes(context):
    params_file = LaunchConfiguration('params_file').perform(context)
    return [action for name in NODES for action in
            respawning_node(NodeLaunch('speech_event', name, name, parameters=(params_file,)))]


def generate_launch_description():
    default_params = os.path.join(get_package_share_directory('speech_event'), 'config',
                                  'speech_event_configuration.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='speech_event parameters (YAML, one group per node)'),
        autostart_argument(),
        OpaqueFunction(function=_nodes),
    ] + ros2_daemon_start())
