"""The models on the GPU next to the CPU, in one run, on a machine with a CUDA GPU.

    scripts/bench gpu [--runs 30]

Each packaged default model (the person detector, the face detector and head-pose model,
Whisper) is loaded by the node's own code twice, on the CPU and on the GPU (inferenceDevice
cuda with no fallback; Whisper device cuda, float16), and run on the same real input: a
640x480 frame of the people photos the scene generator uses, and a real speech clip from
../shared/data/speech_dev (5 s of silence where that is absent). Per model: the median and
p95 latency in ms on each, and their ratio. Prints one JSON line. Where there is no CUDA
GPU (the CPU-only onnxruntime, or no device), it says so and exits 1.
"""

import argparse
import json
import statistics
import sys
import time
import wave
from pathlib import Path

import numpy as np
import onnxruntime
import yaml

from dec_bags import rgbd_scene
from dec_bags.processes import default_params_file
from dec_common.core.onnx_sessions import CUDA
from face_detection.core.face_detector import load_face_detector
from face_detection.core.head_pose_estimator import load_head_pose_estimator
from launch_all.core.nodes import NODES
from person_detection.core.detectors import class_ids_for, load_detector

WORKSPACE = Path(__file__).resolve().parents[2]
SPEECH_CLIP = (WORKSPACE.parent / 'shared' / 'data' / 'speech_dev'
               / 'cmu_arctic_us_aew_a0001.wav')
SCENE = [('astronaut', 160.0, 2.0), ('grace_hopper', 460.0, 2.4)]


def no_gpu_reason():
    if CUDA not in onnxruntime.get_available_providers():
        return ('this onnxruntime has no CUDAExecutionProvider (install onnxruntime-gpu: '
                'see the README, "Robot PC with an NVIDIA GPU")')
    import ctranslate2
    if ctranslate2.get_cuda_device_count() == 0:
        return 'no CUDA device is visible (driver, CUDA_VISIBLE_DEVICES?)'
    return None


def timed(run, runs):
    run()   # warm-up: the first run on a GPU pays for kernel selection
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        run()
        times.append((time.perf_counter() - started) * 1000)
    ordered = sorted(times)
    return {'p50_ms': round(statistics.median(times), 2),
            'p95_ms': round(ordered[int(0.95 * (len(ordered) - 1))], 2)}


def packaged(node):
    return yaml.safe_load(default_params_file(NODES[node]).read_text())[node]['ros__parameters']


def vision_cases(frame):
    person, face = packaged('person_detection'), packaged('face_detection')
    person_model = WORKSPACE / 'person_detection' / 'models' / person['modelFile']
    face_model = WORKSPACE / 'face_detection' / 'models' / face['faceDetectorModel']
    pose_model = WORKSPACE / 'face_detection' / 'models' / face['headPoseModel']

    def person_case(device):
        detector = load_detector(person_model, 0, device, allow_fallback=False)
        classes = class_ids_for(detector.class_names, person['targetClasses'])
        return lambda: detector.detect(frame, person['confidenceThreshold'], classes,
                                       person['nmsThreshold'])

    def face_case(device):
        detector = load_face_detector(face_model, face['sixdrepnetConfidence'], 0, device,
                                      allow_fallback=False)
        return lambda: detector.detect(frame)

    def pose_case(device):
        faces = load_face_detector(face_model, face['sixdrepnetConfidence']).detect(frame)
        estimator = load_head_pose_estimator(pose_model, 0, device, allow_fallback=False)
        return lambda: estimator.estimate(frame, faces)

    return {person_model.name: person_case, face_model.name: face_case,
            pose_model.name: pose_case}


def whisper_case(audio):
    from speech_event.core.segment_transcriber import WhisperTranscriber   # heavy import
    model = WORKSPACE / 'speech_event' / 'models' / packaged('speech_recognition')[
        'whisper_model_id']

    def case(device):
        transcriber = WhisperTranscriber(str(model), device,
                                         'float16' if device == 'cuda' else 'int8', 'en',
                                         local_files_only=True)
        return lambda: transcriber(audio)
    return {model.name: case}


def speech_audio():
    if not SPEECH_CLIP.is_file():
        return np.zeros(16000 * 5, np.float32)
    with wave.open(str(SPEECH_CLIP)) as clip:
        samples = np.frombuffer(clip.readframes(clip.getnframes()), np.int16)
    return samples.astype(np.float32) / 32768


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=30)
    args = parser.parse_args(argv)
    reason = no_gpu_reason()
    if reason is not None:
        print(f'bench gpu: no CUDA GPU to measure: {reason}', file=sys.stderr)
        return 1
    actors = [rgbd_scene.Actor(f'{photo}{index}', photo, [(column, depth)])
              for index, (photo, column, depth) in enumerate(SCENE)]
    frame = next(rgbd_scene.render(rgbd_scene.RgbdScenario(actors))).rgb[:, :, ::-1].copy()
    cases = {**vision_cases(frame), **whisper_case(speech_audio())}
    result = {'benchmark': 'gpu', 'runs': args.runs,
              'providers': onnxruntime.get_available_providers()}
    for name, make in cases.items():
        cpu, gpu = timed(make('cpu'), args.runs), timed(make('cuda'), args.runs)
        result[name] = {'cpu': cpu, 'gpu': gpu,
                        'speed_up_p50': round(cpu['p50_ms'] / gpu['p50_ms'], 1)}
    print(json.dumps(result))
    return 0


if __name__ == '__main__':
    sys.exit(main())
