"""inferenceDevice on the vision nodes as processes, on this CPU-only onnxruntime: asking for
cuda is what a robot PC without onnxruntime-gpu meets. The node runs on the CPU and says so
(ready line, one warning, /diagnostics), or, with allowDeviceFallback false, refuses to start
naming the parameter. The provider choice itself: tests/test_onnx_sessions.py."""

import signal
import subprocess

import onnxruntime
import pytest
from diagnostic_msgs.msg import DiagnosticArray

from conftest import WORKSPACE, log_text, wait_for
from dec_bags.processes import default_params_file, executable_path
from dec_common.core.onnx_sessions import CUDA
from launch_all.core.nodes import NODES

pytestmark = pytest.mark.skipif(CUDA in onnxruntime.get_available_providers(),
                                reason='this onnxruntime has CUDA: no fallback to meet here')


@pytest.mark.parametrize('name', ['person_detection', 'face_detection'])
def test_a_gpu_that_cannot_be_had_falls_back_with_a_warning_or_fails_when_told(
        ros, process_runner, name):
    reports = []
    ros.node.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda msg: reports.extend(msg.status), 10)
    spec = NODES[name]
    command = [executable_path(spec), '--ros-args', '--params-file', default_params_file(spec),
               '-p', 'inferenceDevice:=cuda']
    strict = process_runner(command + ['-p', 'allowDeviceFallback:=false'], name='strict')
    assert strict.wait(timeout=60) == 1
    assert "start-up failed: parameter 'inferenceDevice' = 'cuda'" in log_text(strict)
    falling_back = process_runner(command, name='falling_back')
    wait_for(lambda: falling_back.poll() is not None or 'ready:' in log_text(falling_back),
             60, what=f'{name} to be ready')
    log = log_text(falling_back)
    assert "inferenceDevice 'cuda': CUDAExecutionProvider is not usable here" in log
    assert log.count('is not usable here') == 1, 'one warning, however many models'
    assert 'on CPUExecutionProvider, ' in log
    wait_for(lambda: any(name in status.name and
                         status.hardware_id.endswith(' on CPUExecutionProvider')
                         for status in reports), 30, what='the provider in /diagnostics')
    falling_back.send_signal(signal.SIGINT)
    assert falling_back.wait(timeout=20) == 0


def test_the_gpu_benchmark_says_there_is_no_gpu_and_exits_1():
    result = subprocess.run([str(WORKSPACE / 'scripts' / 'bench'), 'gpu'], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 1
    assert 'bench gpu: no CUDA GPU to measure: this onnxruntime has no CUDAExecutionProvider' \
        in result.stderr
