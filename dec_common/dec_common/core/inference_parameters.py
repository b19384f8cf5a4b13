"""The inference device parameters of the vision nodes (beyond the spec), declared by both."""

from dec_common.core.onnx_sessions import DEVICES
from dec_common.core.parameter_spec import ParameterSpec

INFERENCE_DEVICE_PARAMETER = ParameterSpec(
    'inferenceDevice', 'auto',
    'Where the ONNX models run: cpu; cuda or tensorrt (an NVIDIA GPU, with onnxruntime-gpu); '
    'auto: cuda when onnxruntime can use it, else cpu.', choices=DEVICES)
ALLOW_DEVICE_FALLBACK_PARAMETER = ParameterSpec(
    'allowDeviceFallback', True,
    'When inferenceDevice cuda or tensorrt cannot be had: true runs on the next provider '
    '(the CPU at last) after a warning; false fails at start-up.')
