"""Head-pose accuracy on real labelled faces: ../shared/data/headpose_dev (AFLW2000-3D and
CMU Panoptic photographs with their datasets' angles, kept out of the repository).

    scripts/bench headpose

Each photograph goes through the node's own objects: CenterFace finds the faces, the one
nearest the labelled face box is kept, and each head-pose backend provisioned here reads it:
the default (the face mesh, then WHENet on the faces it reads turned by turnedHeadPoseYaw or
cannot read, its mirror pass from headPoseMirrorYaw), WHENet alone without and with the
mirror pass on every face, the face mesh alone. Per |yaw| band of the labels
(0-30, 30-60, >60 deg) and overall:
  - `euler_mae_deg`: the mean of |yaw|, |pitch| and |roll| errors, and `yaw_pitch_roll_mae`,
    over the rows without the dataset's `large_pitch_or_roll` flag (at large yaw its Euler
    split into pitch and roll is ill-conditioned; the dataset's README says leave them out);
  - `geodesic_deg`: the mean angle of the rotation between estimate and label, every row;
  - `gaze_agreement`: the share of faces whose mutual gaze decision (the node's rule and
    default angle) on the estimate is the one on the label;
  - `no_pose`: labelled faces without a pose (no face found, or the backend read none).
Prints one JSON line.
"""

import json
import math
from types import SimpleNamespace

import cv2
import numpy as np

from dec_bags.headpose_dev import DATA, labelled_faces, nearest_face
from dec_bags.workspace import WORKSPACE
from face_detection.core.face_detector import load_face_detector
from face_detection.core.head_pose import geodesic_error_deg, is_mutual_gaze
from face_detection.core.head_pose_estimator import configured_head_pose, load_head_pose_estimator
from face_detection.face_detection_parameters import PARAMETERS

MODELS = WORKSPACE / 'face_detection' / 'models'
DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}
# name: (model file, mirror pass from this |yaw|, None: none)
BACKENDS = {
    'whenet_mirror_every_face': ('face_detection_whenet.onnx', 0.0),
    'whenet': ('face_detection_whenet.onnx', None),
    'face_mesh': ('face_detection_face_mesh.onnx', None),
}
DEFAULT = 'default_mesh_then_whenet'   # the node's packaged composition
BANDS = (('0-30', 0, 30), ('30-60', 30, 60), ('>60', 60, 181))


def summary(readings, gaze_deg: float) -> dict:
    """readings: (label, estimate or None, ill-conditioned) of one band or all."""
    posed = [(label, pose, ill) for label, pose, ill in readings
             if pose is not None and not math.isnan(pose.yaw)]
    errors = np.array([[abs(p.yaw - t.yaw), abs(p.pitch - t.pitch), abs(p.roll - t.roll)]
                       for t, p, ill in posed if not ill]).reshape(-1, 3)
    return {
        'faces': len(readings), 'no_pose': len(readings) - len(posed),
        'euler_mae_deg': round(float(errors.mean()), 2),
        'yaw_pitch_roll_mae': [round(float(v), 1) for v in errors.mean(0)],
        'euler_rows': len(errors),
        'geodesic_deg': round(float(np.mean([geodesic_error_deg(p, t) for t, p, _ in posed])),
                              2),
        'gaze_agreement': round(float(np.mean([
            is_mutual_gaze(p, gaze_deg) == is_mutual_gaze(t, gaze_deg) for t, p, _ in posed])),
            3),
    }


def main(argv=None):
    gaze_deg = DEFAULTS['sixdrepnetHeadposeAngle']
    detector = load_face_detector(MODELS / DEFAULTS['faceDetectorModel'],
                                  DEFAULTS['sixdrepnetConfidence'])
    # the node's composition from its defaults; on photos, not frames, so nothing is reused
    default = configured_head_pose(
        SimpleNamespace(**DEFAULTS), lambda parameter, mirror: load_head_pose_estimator(
            MODELS / DEFAULTS[parameter], mirror_from_yaw_deg=mirror), turned_every=1)
    backends = {DEFAULT: default, **{
        name: load_head_pose_estimator(MODELS / file, mirror_from_yaw_deg=mirror)
        for name, (file, mirror) in BACKENDS.items()}}
    readings = {name: [] for name in backends}
    for file, label, centre, ill in labelled_faces():
        bgr = cv2.imread(str(DATA / file))
        faces = detector.detect(bgr)
        face = nearest_face(faces, centre) if len(faces) else None
        for name, backend in backends.items():
            pose = None if face is None else backend.estimate(bgr, face)[0]
            readings[name].append((label, pose, ill))
    result = {'benchmark': 'headpose', 'data': str(DATA.relative_to(WORKSPACE.parent)),
              'turned_yaw_deg': DEFAULTS['turnedHeadPoseYaw'], 'gaze_angle_deg': gaze_deg}
    for name, rows in readings.items():
        result[name] = {'all': summary(rows, gaze_deg)}
        for band, low, high in BANDS:
            result[name][band] = summary(
                [r for r in rows if low <= abs(r[0].yaw) < high], gaze_deg)
    print(json.dumps(result))


if __name__ == '__main__':
    main()
