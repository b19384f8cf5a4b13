"""Start speech_recognition and speech_localization on one audio stream (ROS 2 installs only).

The audio_recorder is a data-collection tool and is not started here (spec D4.3.2).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    default_params = os.path.join(get_package_share_directory('speech_event'), 'config',
                                  'speech_event_configuration.yaml')
    params = [LaunchConfiguration('params_file')]
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='speech_event parameters (YAML, one group per node)'),
        Node(package='speech_event', executable='speech_recognition',
             name='speech_recognition', output='screen', parameters=params),
        Node(package='speech_event', executable='speech_localization',
             name='speech_localization', output='screen', parameters=params),
    ])
