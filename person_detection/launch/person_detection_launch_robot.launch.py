"""Start person_detection with its configuration (ROS 2 installs only).

The camera driver selection described in the spec comes with the person detection issue.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    default_params = os.path.join(get_package_share_directory('person_detection'), 'config',
                                  'person_detection_configuration.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='person_detection parameters (YAML)'),
        Node(package='person_detection', executable='person_detection',
             name='person_detection', output='screen',
             parameters=[LaunchConfiguration('params_file')]),
    ])
