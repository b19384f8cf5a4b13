"""Execution providers by inferenceDevice, and the fallback when a GPU cannot be had.

This machine has no GPU and the CPU-only onnxruntime, so asking for cuda or tensorrt here is
exactly the fallback a robot PC without onnxruntime-gpu meets.
"""

import onnx
import onnxruntime
import pytest
from onnx import TensorProto, helper

from dec_common.core.onnx_sessions import (CPU, CUDA, TENSORRT, DeviceError, ModelLoadError,
                                      fallback_warning, open_session, providers_for,
                                      used_providers)


@pytest.fixture(scope='module')
def identity_model(tmp_path_factory):
    graph = helper.make_graph(
        [helper.make_node('Identity', ['x'], ['y'])], 'identity',
        [helper.make_tensor_value_info('x', TensorProto.FLOAT, [1, 3])],
        [helper.make_tensor_value_info('y', TensorProto.FLOAT, [1, 3])])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid('', 13)])
    model.ir_version = 8
    path = tmp_path_factory.mktemp('models') / 'identity.onnx'
    onnx.save(model, path)
    return path


def test_providers_in_the_order_of_the_device_and_only_those_there_are():
    everything = [TENSORRT, CUDA, CPU]
    assert providers_for('cpu', everything) == [CPU]
    assert providers_for('cuda', everything) == [CUDA, CPU]
    assert providers_for('tensorrt', everything) == [TENSORRT, CUDA, CPU]
    assert providers_for('auto', everything) == [CUDA, CPU]
    assert providers_for('tensorrt', [CPU]) == [CPU]
    with pytest.raises(ValueError, match="'tpu' is not one of"):
        providers_for('tpu', everything)


def test_a_warning_only_when_the_device_asked_for_is_not_what_runs():
    assert fallback_warning('cuda', CUDA, [CUDA, CPU]) is None
    assert fallback_warning('auto', CPU, [CPU]) is None        # auto's CPU is a choice
    assert fallback_warning('cpu', CPU, [CPU]) is None
    warning = fallback_warning('tensorrt', CUDA, [TENSORRT, CUDA, CPU])
    assert "inferenceDevice 'tensorrt': TensorrtExecutionProvider is not usable" in warning
    assert 'running on CUDAExecutionProvider' in warning


@pytest.mark.skipif(CUDA in onnxruntime.get_available_providers(),
                    reason='this onnxruntime has CUDA: the fallback is not met here')
@pytest.mark.parametrize('device', ['cuda', 'tensorrt'])
def test_a_gpu_asked_for_without_one_falls_back_to_the_cpu_or_fails_when_told(
        identity_model, device):
    session = open_session(identity_model, device=device)
    provider, warning = used_providers(device, [session])
    assert provider == CPU and 'onnxruntime-gpu' in warning
    assert session.run(None, {'x': [[1.0, 2.0, 3.0]]})[0].tolist() == [[1.0, 2.0, 3.0]]
    with pytest.raises(DeviceError, match=f"parameter 'inferenceDevice' = '{device}': .* "
                                          'allowDeviceFallback is false'):
        open_session(identity_model, device=device, allow_fallback=False)


def test_cpu_and_auto_run_without_a_warning(identity_model):
    for device in ('cpu', 'auto'):
        provider, warning = used_providers(
            device, [open_session(identity_model, threads=1, device=device)])
        assert warning is None and provider in (CPU, CUDA)


def test_a_missing_or_broken_file_is_named(identity_model, tmp_path):
    with pytest.raises(ModelLoadError, match='not found'):
        open_session(tmp_path / 'missing.onnx')
    broken = tmp_path / 'broken.onnx'
    broken.write_bytes(identity_model.read_bytes()[:20])
    with pytest.raises(ModelLoadError, match='does not load'):
        open_session(broken)
