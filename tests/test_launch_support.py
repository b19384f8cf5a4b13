"""The robot launch files' decisions (dec_common.launch_support), tested without ROS launch."""

import pytest

from dec_common.launch_support import camera_driver, camera_from_params, fastdds_profile


def test_camera_is_read_from_the_node_group_then_the_wildcard(tmp_path):
    params = tmp_path / 'p.yaml'
    params.write_text('/**:\n  ros__parameters:\n    camera: pepper\n'
                      'person_detection:\n  ros__parameters:\n    camera: realsense\n')
    assert camera_from_params(str(params), 'person_detection') == 'realsense'
    assert camera_from_params(str(params), 'face_detection') == 'pepper'
    params.write_text('other:\n  ros__parameters:\n    x: 1\n')
    assert camera_from_params(str(params), 'person_detection') == 'realsense'


def test_realsense_driver_gives_the_topics_the_nodes_read():
    driver = camera_driver('realsense')
    assert (driver.package, driver.executable, driver.name, driver.namespace) == \
        ('realsense2_camera', 'realsense2_camera_node', 'camera', '')
    assert driver.parameters['align_depth.enable'] is True
    assert driver.parameters['rgb_camera.color_profile'] == '640x480x15'


def test_pepper_driver_needs_the_robot_address_and_bags_need_no_driver():
    with pytest.raises(ValueError, match='robot_ip'):
        camera_driver('pepper')
    driver = camera_driver('pepper', robot_ip='10.0.0.5', robot_port=9559)
    assert driver.parameters == {'nao_ip': '10.0.0.5', 'nao_port': 9559,
                                 'network_interface': 'eth0'}
    assert camera_driver('bag') is None


def test_fastdds_profile_respects_the_users_choice(monkeypatch):
    monkeypatch.delenv('FASTDDS_DEFAULT_PROFILES_FILE', raising=False)
    assert fastdds_profile('/share/dec_common').endswith('config/fastdds_profile.xml')
    monkeypatch.setenv('FASTDDS_DEFAULT_PROFILES_FILE', '/mine.xml')
    assert fastdds_profile('/share/dec_common') == '/mine.xml'
