"""The person_detection node's parameters (spec Table 2), declared once.

config/person_detection_configuration.yaml mirrors this table.
"""

from dec_common.core.camera_parameters import (CAMERA_PARAMETER, IMAGE_TIMEOUT_PARAMETER,
                                         USE_COMPRESSED_PARAMETER)
from dec_common.core.inference_parameters import (ALLOW_DEVICE_FALLBACK_PARAMETER,
                                             INFERENCE_DEVICE_PARAMETER)
from dec_common.core.lifecycle_parameters import AUTOSTART_PARAMETER
from dec_common.core.parameter_spec import ParameterSpec

PARAMETERS = (
    CAMERA_PARAMETER,
    USE_COMPRESSED_PARAMETER,
    IMAGE_TIMEOUT_PARAMETER,
    ParameterSpec('verboseMode', False,
                  'Log per-frame diagnostics and publish /personDetection/debug and '
                  '/personDetection/depth_debug.', live=True),
    ParameterSpec('confidenceThreshold', 0.1,
                  'Minimum detector confidence (0-1) for a detection to reach the tracker; '
                  'those below trackThreshold only keep existing tracks (BYTETrack\'s second '
                  'association).',
                  minimum=0.0, maximum=1.0, live=True),
    ParameterSpec('targetClasses', ['person'],
                  'COCO class names to detect and track, e.g. [person]; [all] for all 80.',
                  live=True),
    ParameterSpec('trackThreshold', 0.3,
                  'BYTETrack activation threshold: minimum confidence for a detection to start '
                  'a track or to update one in the first association; weaker detections (from '
                  'confidenceThreshold) only keep a track in view.',
                  minimum=0.0, maximum=1.0),
    ParameterSpec('trackConfirmationFrames', 3,
                  'Consecutive frames in which a new track must be matched (by detections from '
                  'trackThreshold up) before it gets an id and is published; one miss ends it, '
                  'so a false detection in a frame or two never becomes a track. 1: at once. '
                  'Tracks born in the first frame are confirmed there (BYTETrack).',
                  minimum=1, maximum=30),
    ParameterSpec('trackBuffer', 30,
                  'Frames a track may stay unmatched before it is removed, counted at 30 fps '
                  '(BYTETrack\'s convention): trackBuffer x frameRate / 30 camera frames.',
                  minimum=1, maximum=10000),
    ParameterSpec('matchThreshold', 0.2,
                  'Minimum IoU between a track\'s predicted box and a detection for BYTETrack to '
                  'match them (first association; among such pairs it prefers IoU x '
                  'confidence).',
                  minimum=0.0, maximum=1.0),
    ParameterSpec('frameRate', 0,
                  'Expected camera frame rate in fps; scales trackBuffer. 0: the camera\'s own '
                  '(15 for realsense, 10 for pepper, as their drivers publish).',
                  minimum=0, maximum=240),
    # beyond Table 2
    ParameterSpec('modelFile', 'person_detection_nanodet_m_384x512.onnx',
                  'Detector model: a file name in the package models/ folder or an absolute '
                  'path. person_detection_nanodet_m_384x512.onnx (embedded default, COCO-80, '
                  'the camera\'s 4:3), person_detection_nanodet_m.onnx (the same at 416x416) '
                  'or the deliverable person_detection_yolov11m.onnx (Ultralytics YOLO layout).'),
    ParameterSpec('detectionInterval', 2,
                  'Run the detector on one camera frame in N. On the frames between, the '
                  'tracks move on their predicted course (the tracker\'s Kalman filter) and '
                  'are published at their predicted boxes with their last confidence; a new '
                  'person gets an id up to N - 1 frames later. 2 halves the detector\'s cost, '
                  'so that both vision nodes keep up with 15 fps on 2 cores; 1: every frame '
                  '(a GPU, or cores to spare).',
                  minimum=1, maximum=10, live=True),
    ParameterSpec('nmsThreshold', 0.45,
                  'IoU above which non-maximum suppression merges two boxes of one class.',
                  minimum=0.05, maximum=1.0, live=True),
    ParameterSpec('inferenceThreads', 1,
                  'ONNX Runtime intra-op threads; 0 lets ONNX Runtime choose (one per core). 1: '
                  'both vision nodes together keep up with 15 fps on 2 cores.',
                  minimum=0, maximum=64),
    INFERENCE_DEVICE_PARAMETER,
    ALLOW_DEVICE_FALLBACK_PARAMETER,
    AUTOSTART_PARAMETER,
)
