"""One colour + depth frame in, the faces on it out: detect, head pose, mutual gaze, the
person each face belongs to, depth and 3-D position. No ROS here; the node wires it up.

Two stages: `find` (the models: faces and head poses), then `identify` (persons, ids,
depth, positions). `find` reads the whole frame, or only the regions where the person boxes
and last frame's faces are (search_regions), which costs a fraction of the frame's pass."""

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from dec_common.core.depth_sampling import NAN3, Intrinsics, roi_depth
from face_detection.core.face_association import associate
from face_detection.core.face_boxes import FaceBoxes, non_maximum_suppression
from face_detection.core.face_detector import FaceDetector
from face_detection.core.face_ids import OwnFaceIds
from face_detection.core.head_pose import HeadPose, is_mutual_gaze
from face_detection.core.head_pose_estimator import HeadPoseEstimator, TurnedFaces
from face_detection.core.person_tracks import PersonBoxes
from face_detection.core.search_regions import FACE_SIDE_PX, search_regions

# Below this box side (pixels) a face is too small for its head pose to mean anything
# (a face of 16 px is 5 m or more from the camera): its pose is unknown, never mutual gaze.
MIN_POSE_FACE_PX = 16
# the cameras' frame size, for the warm-up pass
WARM_UP_SHAPE = (480, 640, 3)
# one face found in two neighbouring regions is kept once (CenterFace's own NMS threshold)
REGIONS_NMS_IOU = 0.3


@dataclass(frozen=True)
class FoundFaces:
    """The first stage's result: the faces and their head poses."""

    boxes: FaceBoxes
    poses: List[HeadPose]
    color_size: Tuple[int, int]             # width, height
    regions: Optional[np.ndarray] = None    # [M, 4] the regions read; None: the whole frame
    scales: Optional[np.ndarray] = None     # [M] the scale each region was read at


@dataclass(frozen=True)
class Face:
    face_id: str
    person_id: str                          # '' when no person track claims the face
    xyxy: Tuple[float, float, float, float]  # colour-image pixels
    confidence: float
    pose: HeadPose
    mutual_gaze: bool
    depth_m: float                          # 0.0 when unknown
    position: Tuple[float, float, float]    # optical frame, metres; NaN when unknown

    @property
    def centre(self) -> Tuple[float, float]:
        return box_centre(self.xyxy)


def box_centre(xyxy: Sequence[float]) -> Tuple[float, float]:
    return (xyxy[0] + xyxy[2]) / 2, (xyxy[1] + xyxy[3]) / 2


class FacePipeline:

    def __init__(self, detector: FaceDetector, head_pose: HeadPoseEstimator,
                 gaze_angle_deg: float, region_face_side_px: Optional[float] = FACE_SIDE_PX):
        """`region_face_side_px`: regions whose faces are known are scaled down to give their
        smallest face this side (search_regions.region_scales); None reads them full size."""
        self.detector = detector
        self.region_face_side_px = region_face_side_px
        self.head_pose = head_pose
        self.gaze_angle_deg = gaze_angle_deg
        self._own_ids = OwnFaceIds()
        self._previous_faces = np.zeros((0, 4), np.float32)

    def warm_up(self) -> None:
        """Run both models once, so the first camera frame does not pay for their set-up."""
        blank = np.zeros(WARM_UP_SHAPE, np.uint8)
        self.detector.detect(blank)
        one_face = FaceBoxes(np.array([[280, 180, 360, 280]], np.float32),
                             np.ones(1, np.float32))
        self.head_pose.estimate(blank, one_face)
        if isinstance(self.head_pose, TurnedFaces):
            self.head_pose.forget()

    def head_poses(self, bgr: np.ndarray, faces: FaceBoxes) -> List[HeadPose]:
        """Head poses of the faces large enough to have one; unknown for the others."""
        sides = np.minimum(faces.xyxy[:, 2] - faces.xyxy[:, 0],
                           faces.xyxy[:, 3] - faces.xyxy[:, 1])
        large = np.flatnonzero(sides >= MIN_POSE_FACE_PX)
        poses = [HeadPose.unknown()] * len(faces)
        if len(large):
            for index, pose in zip(large, self.head_pose.estimate(bgr, faces.take(large))):
                poses[index] = pose
        return poses

    def process(self, bgr: np.ndarray, depth_m: np.ndarray, intrinsics: Optional[Intrinsics],
                persons: Optional[PersonBoxes]) -> List[Face]:
        """Both stages in one call."""
        return self.identify(self.find(bgr), depth_m, intrinsics, persons)

    def find(self, bgr: np.ndarray, person_xyxy: Optional[np.ndarray] = None) -> FoundFaces:
        """The faces on the whole frame, or, given the frame's person boxes ([N, 4], maybe
        none), in search_regions: over the persons and around the faces found the frame
        before, scaled down where the faces are known to be large (with a detector whose
        cost follows the pixels it reads; others read the whole frame)."""
        size = (bgr.shape[1], bgr.shape[0])
        searched = (None if person_xyxy is None or not self.detector.cost_follows_pixels
                    else search_regions(person_xyxy, self._previous_faces, size,
                                        self.region_face_side_px))
        regions, scales = (None, None) if searched is None else searched
        faces = self.detector.detect(bgr) if searched is None else self._detect_in(
            bgr, regions, scales)
        self._previous_faces = faces.xyxy
        return FoundFaces(faces, self.head_poses(bgr, faces), size, regions, scales)

    def _detect_in(self, bgr: np.ndarray, regions: np.ndarray, scales: np.ndarray) -> FaceBoxes:
        found = []
        for (x1, y1, x2, y2), scale in zip(regions, scales):
            faces = self.detector.detect(bgr[y1:y2, x1:x2], scale)
            if len(faces) == 0:
                continue
            offset = np.array([x1, y1], np.float32)
            found.append(FaceBoxes(faces.xyxy + np.tile(offset, 2), faces.confidence,
                                   None if faces.landmarks is None else faces.landmarks + offset))
        if not found:
            return FaceBoxes.empty()
        xyxy = np.concatenate([faces.xyxy for faces in found])
        confidence = np.concatenate([faces.confidence for faces in found])
        landmarks = (None if any(faces.landmarks is None for faces in found)
                     else np.concatenate([faces.landmarks for faces in found]))
        kept = non_maximum_suppression(xyxy, confidence, REGIONS_NMS_IOU)
        return FaceBoxes(xyxy[kept], confidence[kept],
                         None if landmarks is None else landmarks[kept])

    def identify(self, found: FoundFaces, depth_m: np.ndarray,
                 intrinsics: Optional[Intrinsics], persons: Optional[PersonBoxes]) -> List[Face]:
        faces, poses, color_size = found.boxes, found.poses, found.color_size
        person_ids = self._person_ids(faces.xyxy, persons)
        unclaimed = [index for index, person_id in enumerate(person_ids) if not person_id]
        face_ids = list(person_ids)
        for index, own_id in zip(unclaimed, self._own_ids.assign(faces.xyxy[unclaimed])):
            face_ids[index] = own_id
        result = []
        for index in range(len(faces)):
            xyxy = tuple(float(value) for value in faces.xyxy[index])
            depth = roi_depth(depth_m, xyxy, color_size)
            position = (intrinsics.back_project(*box_centre(xyxy), depth)
                        if intrinsics is not None else NAN3)
            result.append(Face(face_ids[index], person_ids[index], xyxy,
                               float(faces.confidence[index]), poses[index],
                               is_mutual_gaze(poses[index], self.gaze_angle_deg), depth,
                               position))
        return result

    @staticmethod
    def _person_ids(faces_xyxy: np.ndarray, persons: Optional[PersonBoxes]) -> List[str]:
        if persons is None:
            return [''] * len(faces_xyxy)
        matches: Sequence[Optional[int]] = associate(faces_xyxy, persons.xyxy)
        return ['' if match is None else persons.track_ids[match] for match in matches]
