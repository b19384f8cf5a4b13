"""Start speech_recognition and speech_localization on one audio stream (ROS 2 installs only).

    ros2 launch speech_event speech_event_launch_robot.launch.py [params_file:=<yaml>]
        [robot_ip:=<Pepper's address>] [password:=<NAOqi 2.9+>]
        [driver_layout:=stack|readme] [autostart:=false]

With robot_ip, naoqi_driver is started first for Pepper's microphones
(dec_common.core.drivers); without, the nodes read the naoqi_driver the user started
(driver_layout:=readme when started as its README says). The audio_recorder is a
data-collection tool and is not started here (spec D4.3.2). Both nodes are restarted after a
crash, not after a start-up failure (dec_common.launch_actions).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from dec_common.core.drivers import driver_plan
from dec_common.core.launch_support import NodeLaunch
from dec_common.launch_actions import (autostart_argument, driver_arguments, driver_layout,
                                       node_action, respawning_node, robot_connection,
                                       ros2_daemon_start)

NODES = ('speech_recognition', 'speech_localization')


def _nodes(context):
    params_file = LaunchConfiguration('params_file').perform(context)
    plan = driver_plan(None, False, True, robot_connection(context), driver_layout(context))
    return [node_action(driver) for driver in plan.drivers] + [
        action for name in NODES for action in respawning_node(NodeLaunch(
            'speech_event', name, name, parameters=(params_file,),
            remappings=plan.remappings))]


def generate_launch_description():
    default_params = os.path.join(get_package_share_directory('speech_event'), 'config',
                                  'speech_event_configuration.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='speech_event parameters (YAML, one group per node)'),
        *driver_arguments(),
        autostart_argument(),
        OpaqueFunction(function=_nodes),
    ] + ros2_daemon_start())
