"""The whole stack: launch_all.launch.py's decisions (launch_all.core.stack), and the launch_all
executable running the nodes in one process with each node's own parameters. The launch file
itself runs with ros2 launch in test_ros2_launch.py."""

import signal

import pytest

from conftest import WORKSPACE, log_text, wait_for
from dec_bags.processes import executable_path
from dec_bags.replay import is_ready
from dec_common.core.drivers import README_TOPICS, RobotConnection
from launch_all.core.nodes import LAUNCH_ALL, NODES
from launch_all.core.stack import (CONFIG_FILES, STACK_NODES, chosen_nodes, configured,
                              stack_plan)
from launch_all.launch_all_application import node_arguments
from speech_event import topics as speech_topics

CONFIGS = {argument: [str(WORKSPACE / package / 'config' / file_name)]
           for argument, (package, file_name) in CONFIG_FILES.items()}
CONFIGS['speech_params'] = [str(WORKSPACE / 'speech_event' / 'config' /
                                'speech_event_configuration.yaml')]


def yaml_file(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_the_driver_then_person_then_face_then_both_speech_nodes():
    plan = stack_plan(CONFIGS)
    assert [n.name for n in plan] == ['camera', 'person_detection', 'face_detection',
                                      'speech_recognition', 'speech_localization']
    assert plan[0].package == 'realsense2_camera'
    for node in plan[1:3]:
        assert node.parameters[-1] == {'camera': 'realsense'}
    for node in plan[3:]:
        assert node.parameters == (*CONFIGS['speech_params'],
                                   {'microphone_topic': speech_topics.MICROPHONE})


def test_the_camera_argument_overrides_the_person_configuration(tmp_path):
    person = yaml_file(tmp_path, 'p.yaml', 'person_detection:\n  ros__parameters:\n'
                                           '    camera: pepper\n')
    with pytest.raises(ValueError, match='robot_ip'):
        stack_plan(dict(CONFIGS, person_params=[person]))
    plan = stack_plan(dict(CONFIGS, person_params=[person]),
                      robot=RobotConnection('10.1.2.3'))
    assert plan[0].package == 'naoqi_driver' and plan[0].parameters[0]['nao_ip'] == '10.1.2.3'
    assert plan[2].parameters[-1] == {'camera': 'pepper'}      # face follows person's camera
    bag = stack_plan(dict(CONFIGS, person_params=[person]), camera='bag')
    assert [n.name for n in bag][:2] == ['person_detection', 'face_detection']
    no_driver = stack_plan(CONFIGS, launch_camera='false')
    assert no_driver[0].name == 'person_detection'
    with pytest.raises(ValueError, match="'launch_camera'"):
        stack_plan(CONFIGS, launch_camera='yes')


def test_later_params_files_win_and_the_speech_nodes_share_one_audio_topic(tmp_path):
    other = yaml_file(tmp_path, 'a.yaml', '/**:\n  ros__parameters:\n'
                                          '    microphone_topic: /mic\n')
    assert configured(CONFIGS['speech_params'] + [other], 'speech_localization',
                      'microphone_topic') == '/mic'
    plan = stack_plan(dict(CONFIGS, speech_params=CONFIGS['speech_params'] + [other]),
                      chosen_nodes('speech_localization,speech_recognition'))
    assert [n.parameters[-1] for n in plan] == [{'microphone_topic': '/mic'}] * 2
    split = yaml_file(tmp_path, 'b.yaml', 'speech_recognition:\n  ros__parameters:\n'
                                          '    microphone_topic: /left\n')
    with pytest.raises(ValueError, match='different audio topics'):
        stack_plan(dict(CONFIGS, speech_params=[split]), chosen_nodes('all'))
    assert stack_plan(dict(CONFIGS, speech_params=[split]), chosen_nodes('all'),
                      audio_topic='/one')[-1].parameters[-1] == {'microphone_topic': '/one'}


def test_naoqi_driver_starts_for_the_microphones_beside_the_realsense():
    plan = stack_plan(CONFIGS, robot=RobotConnection('10.1.2.3', password='secret'))
    assert [n.name for n in plan][:3] == ['camera', 'naoqi_driver', 'person_detection']
    assert plan[1].parameters[0]['password'] == 'secret'
    # without speech nodes, Pepper's driver is not needed
    vision = stack_plan(CONFIGS, chosen_nodes('person_detection'),
                        robot=RobotConnection('10.1.2.3'))
    assert [n.name for n in vision] == ['camera', 'person_detection']


def test_driver_layout_readme_remaps_every_node_to_the_drivers_it_does_not_start():
    readme = stack_plan(CONFIGS, driver_layout='readme')
    # the stack starts the RealSense, not naoqi_driver (no robot_ip): Pepper's README topics
    assert all(dict(n.remappings) == README_TOPICS['naoqi'] for n in readme[1:])
    outside = stack_plan(CONFIGS, launch_camera='false', driver_layout='readme')
    assert dict(outside[0].remappings) == {**README_TOPICS['realsense'],
                                           **README_TOPICS['naoqi']}
    assert all(not n.remappings for n in stack_plan(CONFIGS))
    with pytest.raises(ValueError, match="'driver_layout'"):
        stack_plan(CONFIGS, driver_layout='rs_launch')


def test_nodes_are_chosen_by_name_in_start_order():
    assert [n.name for n in chosen_nodes('face_detection,person_detection')] == \
        ['person_detection', 'face_detection']
    assert chosen_nodes('all') == list(STACK_NODES)
    with pytest.raises(ValueError, match='unknown node.*audio_recorder'):
        chosen_nodes('audio_recorder')


def test_each_node_gets_its_own_arguments():
    launch = stack_plan(CONFIGS, chosen_nodes('person_detection'), camera='bag')[0]
    assert node_arguments(launch) == [
        '--ros-args', '-r', '__node:=person_detection',
        '--params-file', CONFIGS['person_params'][0], '-p', 'camera:="bag"']
    remapped = stack_plan(CONFIGS, chosen_nodes('speech_localization'),
                          driver_layout='readme')[0]
    arguments = node_arguments(remapped)
    assert arguments[arguments.index('/naoqi_driver/audio:=/audio') - 1] == '-r'


def _launch_all(*options):
    return [executable_path(LAUNCH_ALL), *options]


def test_all_nodes_run_in_one_process_and_stop_cleanly(ros, process_runner, tmp_path):
    # a node-name group and /** in one file: read as a separate process would
    person = yaml_file(tmp_path, 'person.yaml',
                       '/**:\n  ros__parameters:\n    imageTimeout: 7.5\n'
                       'person_detection:\n  ros__parameters:\n    confidenceThreshold: 0.3\n')
    process = process_runner(_launch_all('--person-params', CONFIGS['person_params'][0],
                                         '--person-params', person), name='launch_all')
    names = ('person_detection', 'face_detection', 'speech_recognition', 'speech_localization')
    wait_for(lambda: process.poll() is not None or all(is_ready(ros.node, NODES[n])
                                                       for n in names),
             90, what='every node of the stack ready')
    assert process.poll() is None, log_text(process)
    from rcl_interfaces.srv import GetParameters
    client = ros.node.create_client(GetParameters, '/person_detection/get_parameters')
    assert client.wait_for_service(timeout_sec=10)
    future = client.call_async(GetParameters.Request(
        names=['confidenceThreshold', 'imageTimeout', 'camera']))
    values = wait_for(lambda: future.result(), 10, what='the parameters').values
    assert [values[0].double_value, values[1].double_value, values[2].string_value] == \
        [0.3, 7.5, 'realsense']
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=20) == 0, log_text(process)
    assert log_text(process).count('shutting down') == 4


def test_a_node_failing_start_up_is_named(process_runner, tmp_path):
    bad = yaml_file(tmp_path, 'bad.yaml', 'face_detection:\n  ros__parameters:\n'
                                          '    sixdrepnetHeadposeAngle: -3.0\n')
    process = process_runner(_launch_all('--nodes', 'person_detection,face_detection',
                                         '--face-params', bad), name='launch_all')
    assert process.wait(timeout=60) == 1
    output = log_text(process)
    assert "start-up failed: face_detection: parameter 'sixdrepnetHeadposeAngle'" in output, \
        output
