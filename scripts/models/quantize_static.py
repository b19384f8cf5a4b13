"""Quantize an ONNX model to int8 with ONNX Runtime's static quantization, calibrated on
frames generated here, so that a fresh machine makes the same file from the same fp32 model.

    python quantize_static.py FP32.onnx INT8.onnx SPEC_JSON

SPEC is a manifest entry's `quantize` mapping: `format` (QOperator or QDQ), `activations` and
`weights` (QUInt8 or QInt8), `per_channel`, `reduce_range`, and `calibration`: the
dec_bags.rgbd_scene scenario, its frame count, the wall texture's seed, and `preprocess`,
whose pre-processing turns a frame into the model input (person_detection: the node's
detector for this model file; face_detection: its face detector at `max_input_side`).
dec_bags and that package must be importable (provision.py puts their sources on PYTHONPATH).
"""

import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import onnx
import onnx.version_converter
import onnxruntime
from onnxruntime.quantization import (CalibrationDataReader, CalibrationMethod, QuantFormat,
                                      QuantType, quantize_static)
from onnxruntime.quantization.shape_inference import quant_pre_process

# per-channel DequantizeLinear (its axis attribute) needs opset 13
MIN_OPSET = 13


def calibration_frames(calibration: dict):
    """The scenario's rendered frames, BGR as a camera driver gives them to the nodes."""
    from dec_bags import rgbd_scene
    scenario = getattr(rgbd_scene, calibration['scenario'])(calibration['frames'])
    for frame in rgbd_scene.render(scenario, seed=calibration['seed']):
        yield np.ascontiguousarray(frame.rgb[:, :, ::-1])


def model_inputs(fp32: Path, calibration: dict):
    """(input name, the input tensor of each calibration frame) by the node's own
    pre-processing."""
    if calibration['preprocess'] == 'person_detection':
        from person_detection.core.detectors import load_detector
        detector = load_detector(fp32, threads=1)

        def prepare(bgr):
            return detector.prepare(bgr)[0]
    elif calibration['preprocess'] == 'face_detection':
        from face_detection.core.centerface_detector import CenterFaceDetector
        from face_detection.core.model_files import open_session
        detector = CenterFaceDetector(open_session(fp32, 1), fp32, 0.5,
                                      calibration['max_input_side'])

        def prepare(bgr):
            return detector.input_tensor(bgr)[0]
    else:
        raise ValueError(f'unknown calibration preprocess {calibration["preprocess"]!r}')
    name = detector.session.get_inputs()[0].name
    return name, [prepare(bgr) for bgr in calibration_frames(calibration)]


class Frames(CalibrationDataReader):

    def __init__(self, name: str, tensors):
        self._feeds = iter([{name: tensor} for tensor in tensors])

    def get_next(self):
        return next(self._feeds, None)


def sigmoid_ranges(model: Path) -> dict:
    """Each Sigmoid output's quantization range fixed at [0, 1]. Calibrated, it would end at
    the highest score the generated frames reached (0.35 for NanoDet-m's stride 32: the
    people there are not near enough), and every nearer person's score would be clipped."""
    return {output: [{'rmin': np.float32(0.0), 'rmax': np.float32(1.0)}]
            for node in onnx.load(str(model)).graph.node if node.op_type == 'Sigmoid'
            for output in node.output}


def quantize(fp32: Path, int8: Path, spec: dict) -> None:
    # the graph optimiser warns about every unused initializer of CenterFace
    onnxruntime.set_default_logger_severity(3)
    name, tensors = model_inputs(fp32, spec['calibration'])
    with tempfile.TemporaryDirectory(prefix='quantize-') as tmp:
        source = fp32
        model = onnx.load(str(fp32))
        if model.opset_import[0].version < MIN_OPSET:
            source = Path(tmp) / 'opset.onnx'
            onnx.save(onnx.version_converter.convert_version(model, MIN_OPSET), str(source))
        # shape inference and graph optimisation first, as ONNX Runtime recommends; its
        # symbolic shape inference needs sympy, which the run-time venv does not have
        prepared = Path(tmp) / 'prepared.onnx'
        quant_pre_process(str(source), str(prepared), skip_symbolic_shape=True)
        quantize_static(str(prepared), str(int8), Frames(name, tensors),
                        extra_options={'TensorQuantOverrides': sigmoid_ranges(prepared)},
                        quant_format=QuantFormat[spec['format']],
                        activation_type=QuantType[spec['activations']],
                        weight_type=QuantType[spec['weights']],
                        per_channel=spec['per_channel'], reduce_range=spec['reduce_range'],
                        calibrate_method=CalibrationMethod.MinMax)


if __name__ == '__main__':
    quantize(Path(sys.argv[1]), Path(sys.argv[2]), json.loads(sys.argv[3]))
