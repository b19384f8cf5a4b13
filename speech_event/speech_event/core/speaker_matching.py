"""Who said an utterance: the person track whose direction matches the sound's over its span.

Person tracks come with 3-D positions in the colour camera's optical frame (x right, y down,
z forward); sound directions are azimuths in Pepper's head frame (REP-103: x forward, y
left, z up; degrees counter-clockwise from x, as speech_localization gives them). The camera
mount (its optical origin in the head frame and the orientation of its REP-103 body axes
there) takes positions to the head frame, and each track's azimuth is compared with the
sound's:

1. the sound's azimuth over the utterance is the circular mean of the localization
   estimates stamped within the span (widened by `localization_margin_s`), weighted by their
   confidence; no estimate in the span: nobody is matched;
2. each person track seen within the span (widened by `person_margin_s`) has the circular
   mean of its azimuths over those sightings; a track without a valid depth has the azimuth
   of its box centre's viewing ray instead (the bearing needs no depth: the ray's direction,
   rotated to the head frame, has the person's azimuth up to the camera's few centimetres
   from the head's axis), or is skipped when the camera's intrinsics are unknown;
3. the track nearest the sound in azimuth is the speaker if it is within `tolerance_deg`,
   else nobody is.

The microphone array's centre lies 2 mm ahead of the head's z axis; azimuths are taken about
the head's z axis, a difference far below the localization's error.
"""

import math
from collections import deque
from dataclasses import dataclass
from typing import Deque, Dict, List, Optional, Sequence, Tuple

import numpy as np

from dec_common.core.depth_sampling import Intrinsics
from dec_common.core.tracked_objects import tracked_objects

NS_PER_S = 1_000_000_000
# the optical frame's axes (x right, y down, z forward) in the camera body's REP-103 axes
_BODY_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0],
                               [-1.0, 0.0, 0.0],
                               [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class CameraMount:
    """The colour camera in the head frame: its optical origin (metres) and the roll, pitch
    and yaw (degrees, REP-103: pitch > 0 tilts it down) of its body axes."""

    translation: Tuple[float, float, float]
    rpy_deg: Tuple[float, float, float] = (0.0, 0.0, 0.0)

    def rotation(self) -> np.ndarray:
        """Head-frame axes from optical-frame axes."""
        roll, pitch, yaw = np.radians(self.rpy_deg)
        cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                                  math.sin(pitch), math.cos(yaw), math.sin(yaw))
        rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        return rz @ ry @ rx @ _BODY_FROM_OPTICAL

    def to_head(self, points_optical: np.ndarray) -> np.ndarray:
        """[n, 3] optical-frame points in the head frame."""
        points = np.asarray(points_optical, float).reshape(-1, 3)
        return points @ self.rotation().T + np.asarray(self.translation, float)


@dataclass(frozen=True)
class SoundEstimate:
    stamp_ns: int
    azimuth_deg: float
    confidence: float


@dataclass(frozen=True)
class PersonSighting:
    """One track in one person message: its azimuth in the head frame."""

    label: str
    stamp_ns: int
    azimuth_deg: float


@dataclass(frozen=True)
class MatchSettings:
    tolerance_deg: float
    localization_margin_s: float
    person_margin_s: float


@dataclass(frozen=True)
class SpeakerMatch:
    azimuth_deg: float          # NaN without estimates
    estimates: int
    person_label_id: str        # '' when nobody matches
    person_azimuth_deg: float   # NaN when nobody was chosen
    difference_deg: float       # NaN when nobody was chosen
    candidates: int


def wrap_deg(angle: float) -> float:
    """An angle in degrees in (-180, 180]."""
    wrapped = math.fmod(angle, 360.0)
    if wrapped <= -180.0:
        wrapped += 360.0
    elif wrapped > 180.0:
        wrapped -= 360.0
    return wrapped


def circular_mean_deg(angles_deg: Sequence[float],
                      weights: Optional[Sequence[float]] = None) -> float:
    """The weighted circular mean in (-180, 180]; NaN for no angles or no weight."""
    if len(angles_deg) == 0:
        return math.nan
    radians = np.radians(np.asarray(angles_deg, float))
    w = np.ones_like(radians) if weights is None else np.asarray(weights, float)
    x, y = float(np.sum(w * np.cos(radians))), float(np.sum(w * np.sin(radians)))
    if math.hypot(x, y) < 1e-12:
        return math.nan
    return wrap_deg(math.degrees(math.atan2(y, x)))


def person_sightings(labels: Sequence[str], positions: np.ndarray, centroids: np.ndarray,
                     stamp_ns: int, mount: CameraMount,
                     intrinsics: Optional[Intrinsics]) -> List[PersonSighting]:
    """The tracks of one person message as azimuths in the head frame.

    positions: [n, 3] optical-frame points, NaN where depth is unknown; centroids: [n, 2]
    box centres in pixels (u, v). A track without a position gets its image bearing when
    `intrinsics` is given, and is left out otherwise.
    """
    positions = np.asarray(positions, float).reshape(-1, 3)
    centroids = np.asarray(centroids, float).reshape(-1, 2)
    rotation = mount.rotation()
    sightings = []
    for label, position, (u, v) in zip(labels, positions, centroids):
        if np.all(np.isfinite(position)) and position[2] > 0.0:
            x, y, _ = mount.to_head(position)[0]
        elif intrinsics is not None:
            x, y, _ = rotation @ np.array(intrinsics.back_project(u, v, 1.0))
        else:
            continue
        sightings.append(PersonSighting(label, stamp_ns, math.degrees(math.atan2(y, x))))
    return sightings


def tracked_people(message, mount: CameraMount,
                   intrinsics: Optional[Intrinsics]) -> Tuple[int, List[PersonSighting]]:
    """The stamp and the people of a PersonDetection message as sightings: the `person`
    class only (with person_detection's targetClasses wider, a chair must not get a voice);
    ValueError when its arrays disagree."""
    tracks = tracked_objects(message)
    return tracks.stamp_ns, person_sightings(tracks.ids, tracks.positions, tracks.centres,
                                             tracks.stamp_ns, mount, intrinsics)


def match_speaker(start_ns: int, end_ns: int, estimates: Sequence[SoundEstimate],
                  sightings: Sequence[PersonSighting], settings: MatchSettings) -> SpeakerMatch:
    """The person track who said the utterance spanning [start_ns, end_ns] (module doc)."""
    margin = round(settings.localization_margin_s * NS_PER_S)
    heard = [e for e in estimates if start_ns - margin <= e.stamp_ns <= end_ns + margin]
    person_margin = round(settings.person_margin_s * NS_PER_S)
    by_label: Dict[str, List[float]] = {}
    for sighting in sightings:
        if start_ns - person_margin <= sighting.stamp_ns <= end_ns + person_margin:
            by_label.setdefault(sighting.label, []).append(sighting.azimuth_deg)
    person_azimuths = {label: circular_mean_deg(azimuths)
                       for label, azimuths in by_label.items()}
    sound = circular_mean_deg([e.azimuth_deg for e in heard], [e.confidence for e in heard])
    nobody = SpeakerMatch(sound, len(heard), '', math.nan, math.nan, len(person_azimuths))
    if math.isnan(sound) or not person_azimuths:
        return nobody
    differences = {label: abs(wrap_deg(azimuth - sound))
                   for label, azimuth in person_azimuths.items() if not math.isnan(azimuth)}
    if not differences:
        return nobody
    label = min(differences, key=lambda name: (differences[name], name))
    if differences[label] > settings.tolerance_deg:
        return nobody
    return SpeakerMatch(sound, len(heard), label, person_azimuths[label], differences[label],
                        len(person_azimuths))


class SpeakerMatcher:
    """The recent estimates and sightings, kept `history_s` back from the newest stamp."""

    def __init__(self, settings: MatchSettings, history_s: float):
        self.settings = settings
        self._history_ns = round(history_s * NS_PER_S)
        self._estimates: Deque[SoundEstimate] = deque()
        self._sightings: Deque[PersonSighting] = deque()

    def add_estimate(self, estimate: SoundEstimate) -> None:
        self._estimates.append(estimate)
        _forget_before(self._estimates, estimate.stamp_ns - self._history_ns)

    def add_sightings(self, stamp_ns: int, sightings: Sequence[PersonSighting]) -> None:
        """The sightings of one person message (possibly none) stamped `stamp_ns`."""
        self._sightings.extend(sightings)
        _forget_before(self._sightings, stamp_ns - self._history_ns)

    def match(self, start_ns: int, end_ns: int) -> SpeakerMatch:
        return match_speaker(start_ns, end_ns, self._estimates, self._sightings, self.settings)


def _forget_before(items: Deque, oldest_ns: int) -> None:
    while items and items[0].stamp_ns < oldest_ns:
        items.popleft()
