"""Start the camera driver, person_detection and face_detection (ROS 2 installs only).

    ros2 launch face_detection face_detection_launch_robot.launch.py [launch_camera:=false]
        [robot_ip:=<Pepper's address>] [password:=<NAOqi 2.9+>] [driver_layout:=stack|readme]
        [launch_person_detection:=false] [autostart:=false]

What starts is decided by face_detection.core.launch_plan (tested where launch cannot run); this
file only turns its plan into launch actions. face_detection starts once person_detection's
process has started, so that person tracks are there for its first frames. Both are
restarted after a crash, not after a start-up failure (dec_common.launch_actions).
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
from face_detection.core.launch_plan import launch_plan

RESPAWNED = ('person_detection', 'face_detection')   # not the camera driver
ARGUMENTS = (
    ('launch_camera', 'true', 'start the camera driver (false when replaying a bag)'),
    ('launch_person_detection', 'true',
     'start person_detection too (false when another launch file starts it)'),
    ('face_params_file', os.path.join(get_package_share_directory('face_detection'), 'config',
                                      'face_detection_configuration.yaml'),
     'face_detection parameters (YAML); its camera picks the driver'),
    ('person_params_file', os.path.join(get_package_share_directory('person_detection'),
                                        'config', 'person_detection_configuration.yaml'),
     'person_detection parameters (YAML)'),
)


def _nodes(context):
    argument = {name: LaunchConfiguration(name).perform(context) for name, _, _ in ARGUMENTS}
    plan = launch_plan(argument['face_params_file'], argument['person_params_file'],
                       argument['launch_camera'], argument['launch_person_detection'],
                       robot_connection(context), driver_layout(context))
    *first, face = [respawning_node(n) if n.name in RESPAWNED else [node_action(n)]
                    for n in plan]
    person = next((actions for actions, n in zip(first, plan) if n.name == 'person_detection'),
                  None)
    if person is None:
        return [action for actions in first for action in actions] + face
    # once only, so that a respawn of person_detection does not start a second face_detection
    return [action for actions in first for action in actions] + [RegisterEventHandler(
        OnProcessStart(target_action=person[-1], on_start=face, handle_once=True))]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=description)
         for name, default, description in ARGUMENTS]
        + driver_arguments()
        + [SetEnvironmentVariable('FASTDDS_DEFAULT_PROFILES_FILE', fastdds_profile(
            get_package_share_directory('dec_common'))),
           autostart_argument(), OpaqueFunction(function=_nodes)]
        + ros2_daemon_start())
