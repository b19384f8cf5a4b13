"""Which drivers a launch starts and how the stack's nodes reach the others
(dec_common.core.drivers), without ROS launch."""

import pytest

from dec_common.core import drivers
from dec_common.core.drivers import README_TOPICS, RobotConnection, driver_plan

ROBOT = RobotConnection('10.0.0.5')


def packages(plan):
    return [driver.package for driver in plan.drivers]


def test_the_realsense_driver_gives_the_topics_the_nodes_read():
    plan = driver_plan('realsense', launch_camera=True, audio=False)
    (driver,) = plan.drivers
    assert (driver.package, driver.executable, driver.name, driver.namespace) == \
        ('realsense2_camera', 'realsense2_camera_node', 'camera', '')
    settings = driver.parameters[0]
    assert settings['align_depth.enable'] is True
    assert settings['rgb_camera.color_profile'] == '640x480x15'
    assert plan.remappings == ()


def test_naoqi_driver_for_pepper_needs_the_address_and_passes_the_password():
    with pytest.raises(ValueError, match='robot_ip'):
        driver_plan('pepper', launch_camera=True, audio=False)
    plan = driver_plan('pepper', True, False, RobotConnection('10.0.0.5', password='pw'))
    (driver,) = plan.drivers
    assert driver.namespace == 'naoqi_driver'
    assert driver.parameters[0] == {'nao_ip': '10.0.0.5', 'nao_port': 9559, 'password': 'pw',
                                    'network_interface': 'eth0'}
    # one naoqi_driver for Pepper's cameras and its microphones
    assert packages(driver_plan('pepper', True, True, ROBOT)) == ['naoqi_driver']


def test_the_microphones_are_peppers_whichever_camera():
    assert packages(driver_plan('realsense', True, True, ROBOT)) == [
        'realsense2_camera', 'naoqi_driver']
    assert packages(driver_plan(None, False, True, ROBOT)) == ['naoqi_driver']
    # no address: the user runs naoqi_driver (or replays a bag)
    assert packages(driver_plan('realsense', True, True)) == ['realsense2_camera']
    assert packages(driver_plan('bag', True, False, ROBOT)) == []


def test_readme_layout_remaps_only_the_drivers_the_stack_does_not_start():
    assert dict(driver_plan('realsense', False, True, layout='readme').remappings) == {
        **README_TOPICS['realsense'], **README_TOPICS['naoqi']}
    assert dict(driver_plan('realsense', True, True, layout='readme').remappings) == \
        README_TOPICS['naoqi']
    assert driver_plan('realsense', True, True, ROBOT, 'readme').remappings == ()
    remapped = dict(driver_plan('realsense', False, False, layout='readme').remappings)
    assert remapped['/camera/aligned_depth_to_color/image_raw'] == \
        '/camera/camera/aligned_depth_to_color/image_raw'
    assert remapped['/naoqi_driver/audio'] == '/audio'
    with pytest.raises(ValueError, match="'driver_layout' must be one of stack, readme"):
        driver_plan('realsense', True, True, layout='rs_launch')


def test_the_readme_topics_cover_every_topic_the_nodes_read_by_default():
    from pathlib import Path
    import yaml
    topics_file = Path(drivers.__file__).parents[2] / 'data' / 'pepper_topics.yaml'
    defaults = set(yaml.safe_load(topics_file.read_text()).values())
    remapped = set(README_TOPICS['realsense']) | set(README_TOPICS['naoqi'])
    assert defaults <= remapped | {'/naoqi_driver/audio'}, defaults - remapped


def test_the_connection_arguments_are_checked_by_name():
    arguments = {'robot_ip': ' 10.0.0.5 ', 'robot_port': '9503', 'network_interface': 'wlan0',
                 'password': 'pw'}
    assert drivers.robot_connection(arguments) == RobotConnection('10.0.0.5', 9503, 'wlan0',
                                                                  'pw')
    for port in ('', 'http', '0', '70000'):
        with pytest.raises(ValueError, match="'robot_port'"):
            drivers.robot_connection(dict(arguments, robot_port=port))
