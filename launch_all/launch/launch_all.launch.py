"""Start the whole perception stack (ROS 2 installs only).

    ros2 launch launch_all launch_all.launch.py [camera:=realsense|pepper|<bag>]
        [launch_camera:=false] [robot_ip:=<Pepper's address>] [password:=<NAOqi 2.9+>]
        [driver_layout:=stack|readme] [nodes:=all|a,b,...] [audio_topic:=<topic>]
        [person_params:=<yaml>] [face_params:=<yaml>] [speech_params:=<yaml>]
        [autostart:=false]

What starts, in which order and with which parameters is decided by launch_all.core.stack
(tested where launch cannot run): the drivers (the camera's; naoqi_driver for Pepper's
microphones when robot_ip is given), person_detection, then face_detection once
person_detection's process has started, then both speech nodes on one audio stream.
Every node but the driver is restarted after a crash at run time, at most
launch_support.MAX_RESPAWNS times; a node that fails start-up (exit code 1, bad configuration
or a missing model) is not, and the others keep running.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import (DeclareLaunchArgument, OpaqueFunction, RegisterEventHandler,
                            SetEnvironmentVariable)
from launch.event_handlers import OnProcessStart
from launch.substitutions import LaunchConfiguration

from dec_common.core.launch_support import fastdds_profile
from dec_common.launch_actions import (autostart_argument, driver_arguments, driver_layout,
                                       node_action, respawning_node, robot_connection,
                                       ros2_daemon_start)
from launch_all.core.stack import CONFIG_FILES, NODES_BY_NAME, chosen_nodes, stack_plan


def _config(package, file_name):
    return os.path.join(get_package_share_directory(package), 'config', file_name)


ARGUMENTS = (
    ('nodes', 'all', 'comma-separated stack nodes to start, or all'),
    ('camera', '', 'realsense, pepper or another value (bag replay, no driver); '
                   "default: person_params' camera"),
    ('launch_camera', 'true', 'start the camera driver (false when replaying a bag)'),
    ('audio_topic', '', "the speech nodes' audio topic; default: speech_params' one"),
) + tuple((argument, _config(package, file_name), f'{package} parameters (YAML)')
          for argument, (package, file_name) in CONFIG_FILES.items())


def _nodes(context):
    argument = {name: LaunchConfiguration(name).perform(context) for name, _, _ in ARGUMENTS}
    plan = stack_plan({name: [argument[name]] for name in CONFIG_FILES},
                      chosen_nodes(argument['nodes']), argument['camera'],
                      argument['launch_camera'], argument['audio_topic'],
                      robot_connection(context), driver_layout(context))
    # each node as its actions: the stack's nodes with their respawn handler, the driver alone
    started = {n.name: respawning_node(n) if n.name in NODES_BY_NAME else [node_action(n)]
               for n in plan}
    if 'person_detection' in started and 'face_detection' in started:
        # face_detection waits for person_detection's first process, so tracks are there
        # early; once only, so that a respawn of person_detection does not start a second one
        person = started['person_detection'][-1]
        face = started.pop('face_detection')
        started['face_detection'] = [RegisterEventHandler(OnProcessStart(
            target_action=person, on_start=face, handle_once=True))]
    return [action for actions in started.values() for action in actions]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=description)
         for name, default, description in ARGUMENTS]
        + driver_arguments()
        + [SetEnvironmentVariable('FASTDDS_DEFAULT_PROFILES_FILE', fastdds_profile(
            get_package_share_directory('dec_common'))),
           autostart_argument(), OpaqueFunction(function=_nodes)]
        + ros2_daemon_start())
