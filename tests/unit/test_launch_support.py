"""The robot launch files' shared decisions (dec_common.core.launch_support), without ROS launch."""

import pytest

from dec_common.core.launch_support import (MAX_RESPAWNS, configured, fastdds_profile,
                                            parse_flag, respawn_decision)


def test_parameters_are_read_as_ros_reads_params_files(tmp_path):
    first, second = tmp_path / 'a.yaml', tmp_path / 'b.yaml'
    first.write_text('/**:\n  ros__parameters:\n    camera: pepper\n'
                     'person_detection:\n  ros__parameters:\n    camera: realsense\n')
    second.write_text('face_detection:\n  ros__parameters:\n    camera: bag\n')
    assert configured([str(first)], 'person_detection', 'camera') == 'realsense'
    assert configured([str(first)], 'face_detection', 'camera') == 'pepper'
    assert configured([str(first), str(second)], 'face_detection', 'camera') == 'bag'
    assert configured([str(second)], 'person_detection', 'camera') is None


def test_flags_and_the_fastdds_profile(monkeypatch):
    assert parse_flag('launch_camera', 'True') is True
    with pytest.raises(ValueError, match="'launch_camera'"):
        parse_flag('launch_camera', 'yes')
    monkeypatch.delenv('FASTDDS_DEFAULT_PROFILES_FILE', raising=False)
    assert fastdds_profile('/share/dec_common').endswith('config/fastdds_profile.xml')
    monkeypatch.setenv('FASTDDS_DEFAULT_PROFILES_FILE', '/mine.xml')
    assert fastdds_profile('/share/dec_common') == '/mine.xml'


def test_a_crash_is_restarted_a_bounded_number_of_times_a_start_up_failure_never():
    assert respawn_decision(-9, 0) == (True, f'crashed (killed by signal 9); restart 1 of '
                                             f'{MAX_RESPAWNS}')
    assert respawn_decision(-11, MAX_RESPAWNS - 1)[0] is True
    assert respawn_decision(134, 2) == (True, f'crashed (exit code 134); restart 3 of '
                                              f'{MAX_RESPAWNS}')
    respawn, reason = respawn_decision(-9, MAX_RESPAWNS)
    assert not respawn and f'after {MAX_RESPAWNS} restarts' in reason
    respawn, reason = respawn_decision(1, 0)
    assert not respawn and reason.startswith('start-up failed (exit code 1')
    assert respawn_decision(0, 0) == (False, 'stopped cleanly; not restarted')
