"""The face launch file's decisions (face_detection.core.launch_plan); the launch file itself runs
with ros2 launch in test_ros2_launch.py."""

import pytest

from conftest import WORKSPACE
from dec_common.core.drivers import RobotConnection
from face_detection.core.launch_plan import configured_camera, launch_plan

FACE_CONFIG = WORKSPACE / 'face_detection' / 'config' / 'face_detection_configuration.yaml'
PERSON_CONFIG = WORKSPACE / 'person_detection' / 'config' / 'person_detection_configuration.yaml'


def face_config(tmp_path, camera):
    path = tmp_path / 'face.yaml'
    path.write_text(f'face_detection:\n  ros__parameters:\n    camera: {camera}\n')
    return path


def names(plan):
    return [node.name for node in plan]


def test_the_camera_is_read_from_the_configuration(tmp_path):
    assert configured_camera(FACE_CONFIG) == 'realsense'
    assert configured_camera(face_config(tmp_path, 'pepper')) == 'pepper'
    wildcard = tmp_path / 'all.yaml'
    wildcard.write_text('/**:\n  ros__parameters:\n    camera: video\n')
    assert configured_camera(wildcard) == 'video'


def test_realsense_driver_then_person_then_face_detection():
    plan = launch_plan(FACE_CONFIG, PERSON_CONFIG)
    assert names(plan) == ['camera', 'person_detection', 'face_detection']
    driver, person, face = plan
    assert (driver.package, driver.executable, driver.namespace) == (
        'realsense2_camera', 'realsense2_camera_node', '')
    settings = driver.parameters[0]
    assert settings['rgb_camera.color_profile'] == settings['depth_module.depth_profile'] == \
        '640x480x15'
    assert settings['align_depth.enable'] and settings['enable_sync']
    assert settings['color_qos'] == settings['depth_qos'] == 'SENSOR_DATA'   # best effort
    # person_detection follows the face configuration's camera
    assert person.parameters == (str(PERSON_CONFIG), {'camera': 'realsense'})
    assert face.parameters == (str(FACE_CONFIG),)


def test_no_driver_when_replaying_or_for_a_camera_without_one(tmp_path):
    assert names(launch_plan(FACE_CONFIG, PERSON_CONFIG, launch_camera='false')) == [
        'person_detection', 'face_detection']
    assert names(launch_plan(face_config(tmp_path, 'video'), PERSON_CONFIG)) == [
        'person_detection', 'face_detection']


def test_pepper_needs_the_robot_address(tmp_path):
    pepper = face_config(tmp_path, 'pepper')
    with pytest.raises(ValueError, match='robot_ip'):
        launch_plan(pepper, PERSON_CONFIG)
    driver, person, _face = launch_plan(pepper, PERSON_CONFIG, robot=RobotConnection(
        '10.0.0.7', network_interface='wlan0'))
    assert (driver.package, driver.executable, driver.namespace) == (
        'naoqi_driver', 'naoqi_driver_node', 'naoqi_driver')
    assert driver.parameters[0] == {'nao_ip': '10.0.0.7', 'nao_port': 9559,
                                    'password': 'no_password', 'network_interface': 'wlan0'}
    assert person.parameters[1] == {'camera': 'pepper'}
    assert names(launch_plan(pepper, PERSON_CONFIG, launch_camera='False')) == [
        'person_detection', 'face_detection']


def test_person_detection_can_be_left_to_another_launch_file():
    assert names(launch_plan(FACE_CONFIG, PERSON_CONFIG, launch_camera='false',
                             launch_person_detection='false')) == ['face_detection']


def test_a_bad_flag_is_refused_by_name():
    with pytest.raises(ValueError, match="'launch_camera'"):
        launch_plan(FACE_CONFIG, PERSON_CONFIG, launch_camera='yes')
    with pytest.raises(ValueError, match="'driver_layout'"):
        launch_plan(FACE_CONFIG, PERSON_CONFIG, driver_layout='')


def test_a_camera_started_by_its_readme_is_reached_by_remapping():
    *_, person, face = launch_plan(FACE_CONFIG, PERSON_CONFIG, launch_camera='false',
                                   driver_layout='readme')
    assert dict(person.remappings)['/camera/color/image_raw'] == \
        '/camera/camera/color/image_raw'
    assert person.remappings == face.remappings
