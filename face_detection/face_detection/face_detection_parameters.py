"""The face_detection node's parameters (spec Table 5), declared once.

config/face_detection_configuration.yaml mirrors this table.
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
    ParameterSpec('verboseMode', False,
                  'Log per-frame diagnostics and publish an annotated debug image on '
                  '/faceDetection/debug.', live=True),
    IMAGE_TIMEOUT_PARAMETER,
    ParameterSpec('sixdrepnetConfidence', 0.5,
                  'Minimum face detector confidence (0-1) for a face to be kept.',
                  minimum=0.0, maximum=1.0, live=True),
    ParameterSpec('sixdrepnetHeadposeAngle', 10.0,
                  'Largest |yaw|, |pitch| and |roll| in degrees for a face to count as '
                  'mutual gaze.',
                  minimum=0.0, maximum=90.0, live=True),
    ParameterSpec('requirePersonDetection', True,
                  'Associate faces with the person tracks on /personDetection/data; when '
                  'false the node gives faces ids of its own.'),
    ParameterSpec('objectDetectionTimeout', 1.0,
                  'Seconds after which person detections are stale and no longer used; also '
                  'the longest a frame waits for the person answer of its own stamp.',
                  minimum=0.0, maximum=3600.0, live=True),
    # beyond Table 5
    ParameterSpec('faceSearchArea', 'persons',
                  'Where the face detector looks: persons reads only the top of each person '
                  'box of the frame\'s /personDetection/data answer and around the faces of '
                  'the frame before (a fraction of the cost; a face whose person is not '
                  'detected is not found), and the whole frame when the frame has no person '
                  'answer; frame reads the whole frame always. persons needs '
                  'requirePersonDetection.',
                  choices=('persons', 'frame'), live=True),
    ParameterSpec('faceDetectorModel', 'face_detection_centerface.onnx',
                  'Face detector: a file name in the package models/ folder or an absolute '
                  'path. face_detection_centerface.onnx (provisioned default) or the '
                  'deliverable face_detection_goldYOLO.onnx; the file\'s layout picks the code.'),
    ParameterSpec('headPoseModel', 'face_detection_face_mesh.onnx',
                  'Head-pose model for every face: a file name in the package models/ folder '
                  'or an absolute path. face_detection_face_mesh.onnx (provisioned default), '
                  'face_detection_whenet.onnx (provisioned) or the deliverable '
                  'face_detection_sixdrepnet360.onnx; the file\'s layout picks the code.'),
    ParameterSpec('turnedHeadPoseModel', 'face_detection_whenet.onnx',
                  'Head-pose model that reads again the faces headPoseModel reads turned by '
                  'turnedHeadPoseYaw or more, or cannot read (WHENet, the provisioned default, '
                  'covers the full circle of yaw); a file as for headPoseModel, or empty for '
                  'none.'),
    ParameterSpec('turnedHeadPoseYaw', 20.0,
                  '|yaw| in degrees from which headPoseModel\'s reading of a face is replaced '
                  'by turnedHeadPoseModel\'s.',
                  minimum=0.0, maximum=180.0),
    ParameterSpec('headPoseMirrorPass', True,
                  'Average a face\'s head pose with the one read on its mirror image (WHENet '
                  'and SixDRepNet360, not the face mesh), for the faces they read at '
                  'headPoseMirrorYaw or more: twice their cost on those faces.'),
    ParameterSpec('headPoseMirrorYaw', 60.0,
                  '|yaw| in degrees from which the mirror pass reads a face again, mirrored '
                  '(where it pays most); 0: every face, its mirror image in the same call.',
                  minimum=0.0, maximum=180.0),
    ParameterSpec('inferenceThreads', 1,
                  'ONNX Runtime intra-op threads per model; 0 lets ONNX Runtime choose (one per '
                  'core). 1: both vision nodes together keep up with 15 fps on 2 cores.',
                  minimum=0, maximum=64),
    INFERENCE_DEVICE_PARAMETER,
    ALLOW_DEVICE_FALLBACK_PARAMETER,
    AUTOSTART_PARAMETER,
)
