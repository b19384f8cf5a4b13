"""Start the whole perception stack (ROS 2 installs only).

Each package's launch file in turn; camera driver selection and respawn come with the
whole-stack issue.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource


def _include(package, launch_file):
    path = os.path.join(get_package_share_directory(package), 'launch', launch_file)
    return IncludeLaunchDescription(PythonLaunchDescriptionSource(path))


def generate_launch_description():
    return LaunchDescription([
        _include('person_detection', 'person_detection_launch_robot.launch.py'),
        _include('face_detection', 'face_detection_launch_robot.launch.py'),
        _include('speech_event', 'speech_event_launch_robot.launch.py'),
    ])
