"""The robot runs ROS 2 Humble on Python 3.10: no newer syntax, no API that Humble lacks.

Python 3.10 is checked twice: every file parses with 3.10's grammar, and vermin (a tool that
knows in which version each standard-library module, function and argument appeared) finds
nothing that needs 3.11. The list of missing ROS APIs is the one measured in
shared/research/ros2-on-pip.md.
"""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

WORKSPACE = Path(__file__).resolve().parents[2]
THIS_FILE = Path(__file__).resolve()

HUMBLE_MISSING = {
    r'\btry_shutdown\s*\(': 'rclpy.try_shutdown()',
    r'with\s+rclpy\.init\s*\(': 'rclpy.init() as a context manager',
    r'with\s+(rclpy\.create_node|\w*Executor|Node)\s*\(': 'Node/Executor as context manager',
    r'create_timer\([^)]*autostart': 'create_timer(autostart=)',
    r'\.call\([^)]*timeout_sec': 'Client.call(timeout_sec=)',
    r'\.get_publisher_count\s*\(': 'Subscription.get_publisher_count() (use count_publishers)',
    r'rclpy\.event_handler': 'rclpy.event_handler (Humble: rclpy.qos_event)',
    r'\bwait_for_node\s*\(': 'Node.wait_for_node()',
    r'\bcount_(clients|services)\s*\(': 'Node.count_clients()/count_services()',
    r'rclpy\.parameter_client': 'rclpy.parameter_client',
    r'\bParameterEventHandler\b': 'ParameterEventHandler',
    r'\bEventsExecutor\b': 'EventsExecutor',
    r'qos_profile_best_available|best_available': 'best-available QoS',
    r'ContentFilterOptions|content_filter': 'content-filtered topics',
    r'configure_introspection': 'service introspection',
    r'add_(pre|post)_set_parameters_callback': 'pre/post set-parameter callbacks',
    r'\bPushROSNamespace\b': 'PushROSNamespace (Humble: PushRosNamespace)',
    r'\b(IfElseSubstitution|EqualsSubstitution|FileContent)\b': 'launch substitutions newer '
                                                                   'than Humble',
    r'^\s*import\s+tomllib|from\s+tomllib': 'tomllib (Python 3.11)',
    r'\bExceptionGroup\b|\bTaskGroup\b|\bStrEnum\b': 'Python 3.11 standard library',
    r'from\s+typing\s+import[^\n]*\bSelf\b|datetime\.UTC\b': 'Python 3.11 standard library',
}


def _python_files():
    listed = subprocess.run(['git', 'ls-files', '-co', '--exclude-standard', '*.py'],
                            cwd=WORKSPACE, capture_output=True, text=True, check=True).stdout
    files = [WORKSPACE / line for line in listed.splitlines()]
    files += [path for path in (WORKSPACE / 'scripts').iterdir()
              if path.is_file() and path.read_bytes().startswith(b'#!/usr/bin/env python')]
    return [path for path in files if path.exists() and path.resolve() != THIS_FILE]


FILES = _python_files()


def test_there_is_code_to_check():
    assert len(FILES) > 20


@pytest.mark.parametrize('path', FILES, ids=[str(p.relative_to(WORKSPACE)) for p in FILES])
def test_parses_as_python_3_10(path):
    ast.parse(path.read_text(), filename=str(path), feature_version=(3, 10))


def test_no_api_newer_than_humble():
    problems = []
    for path in FILES:
        text = path.read_text()
        for pattern, what in HUMBLE_MISSING.items():
            for match in re.finditer(pattern, text, flags=re.MULTILINE):
                line = text.count('\n', 0, match.start()) + 1
                problems.append(f'{path.relative_to(WORKSPACE)}:{line}: {what}')
    assert not problems, 'not available on Humble / Python 3.10:\n' + '\n'.join(problems)


def test_the_check_catches_newer_syntax():
    with pytest.raises(SyntaxError):
        ast.parse('try:\n    pass\nexcept* ValueError:\n    pass\n', feature_version=(3, 10))
    with pytest.raises(SyntaxError):
        ast.parse('type Alias = int\n', feature_version=(3, 10))


VERMIN = Path(sys.executable).parent / 'vermin'


def _vermin(*paths):
    return subprocess.run([str(VERMIN), '--target=3.10-', '--violations', '--no-tips',
                           '--eval-annotations', *map(str, paths)],
                          capture_output=True, text=True, timeout=120)


def test_vermin_finds_nothing_newer_than_python_3_10():
    result = _vermin(*FILES)
    assert result.returncode == 0, result.stdout + result.stderr


def test_vermin_catches_the_standard_library_of_3_11(tmp_path):
    newer = tmp_path / 'newer.py'
    newer.write_text('import tomllib\nimport datetime\nprint(datetime.UTC)\n')
    result = _vermin(newer)
    assert result.returncode != 0
    assert "'tomllib' module requires" in result.stdout
    assert "'datetime.UTC' member requires" in result.stdout
