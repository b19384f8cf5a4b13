"""ONNX Runtime sessions for every node's models, on the device the user chose.

`inferenceDevice` picks the execution providers, in order: `cpu`; `cuda` (CUDA, then the
CPU); `tensorrt` (TensorRT, CUDA, then the CPU); `auto` (CUDA when onnxruntime-gpu can use
it, else the CPU). A GPU provider that this onnxruntime lacks, or that fails to start (no
driver, missing CUDA libraries), falls back to the next one with one warning, or, when
fallback is not allowed, fails naming the parameter. The provider a session really got is
read back from it, because onnxruntime itself falls back silently when a provider fails.
"""

from pathlib import Path
from typing import Iterable, List, Optional, Sequence, Tuple, Union

import onnxruntime

DEVICES = ('cpu', 'cuda', 'tensorrt', 'auto')
CPU, CUDA, TENSORRT = ('CPUExecutionProvider', 'CUDAExecutionProvider',
                       'TensorrtExecutionProvider')
_WANTED = {'cpu': (CPU,), 'cuda': (CUDA, CPU), 'tensorrt': (TENSORRT, CUDA, CPU),
           'auto': (CUDA, CPU)}
# the device the user named, and the provider that means it
_ASKED_FOR = {'cuda': CUDA, 'tensorrt': TENSORRT}
GPU_HOW_TO = ('on a machine with an NVIDIA GPU, install onnxruntime-gpu in place of '
              'onnxruntime, with its CUDA libraries')


class ModelLoadError(RuntimeError):
    """A model file that is missing or does not load; or a device that cannot be had."""


class DeviceError(ModelLoadError):
    """The device asked for cannot be used and fallback is not allowed."""


def providers_for(device: str, available: Sequence[str]) -> List[str]:
    """The providers to ask onnxruntime for, in order: those of `device` it has."""
    if device not in DEVICES:
        raise ValueError(f"device {device!r} is not one of {', '.join(DEVICES)}")
    return [provider for provider in _WANTED[device] if provider in available]


def fallback_warning(device: str, used: str, available: Sequence[str]) -> Optional[str]:
    """What to tell the user when `device` was asked for and `used` is what ran."""
    wanted = _ASKED_FOR.get(device)
    if wanted is None or used == wanted:
        return None
    return (f"inferenceDevice '{device}': {wanted} is not usable here (onnxruntime has "
            f"{', '.join(available)}); running on {used}. For the GPU: {GPU_HOW_TO}")


def open_session(path: Union[str, Path], threads: int = 0, device: str = 'cpu',
                 allow_fallback: bool = True) -> onnxruntime.InferenceSession:
    """A session on `path`, on `device`; ModelLoadError (or DeviceError) when it cannot be.

    A fallback from the device asked for is allowed silently here: the node says it once for
    all its sessions (`used_providers`)."""
    path = Path(path)
    if not path.is_file():
        raise ModelLoadError(f'model file {path} not found')
    options = onnxruntime.SessionOptions()
    options.log_severity_level = 3
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    # idle worker threads sleep instead of spinning: on a small robot PC the nodes share cores
    options.add_session_config_entry('session.intra_op.allow_spinning', '0')
    available = onnxruntime.get_available_providers()
    try:
        session = onnxruntime.InferenceSession(str(path), options,
                                               providers=providers_for(device, available))
    except Exception as error:  # noqa: BLE001 - onnxruntime raises several unrelated types
        raise ModelLoadError(f'model file {path} does not load (corrupt or truncated?): '
                             f'{error}') from None
    if not allow_fallback and fallback_warning(device, session.get_providers()[0], available):
        raise DeviceError(
            f"parameter 'inferenceDevice' = {device!r}: {_ASKED_FOR[device]} is not usable "
            f"here (onnxruntime has {', '.join(available)}) and allowDeviceFallback is "
            f"false; {GPU_HOW_TO}")
    return session


def used_providers(device: str, sessions: Iterable[onnxruntime.InferenceSession]
                   ) -> Tuple[str, Optional[str]]:
    """The providers a node's sessions run on, for its ready line and /diagnostics, and the
    fallback warning to log once (None when each got what `device` asked for)."""
    used = sorted({session.get_providers()[0] for session in sessions})
    available = onnxruntime.get_available_providers()
    warnings = [fallback_warning(device, provider, available) for provider in used]
    return ', '.join(used), next((warning for warning in warnings if warning), None)
