"""A replay's recorded outputs (an MCAP bag), read into plain per-frame records, for
scoring (compare), rendering (the main job's video) and summaries."""

import bisect
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from rosbags.highlevel import AnyReader

from dec_bags.typestore import typestore
from dec_common.core.stamps import stamp_ns
from dec_common.core.tracked_objects import tracked_objects
from face_detection import topics as face_topics
from person_detection import topics as person_topics
from speech_event import topics as speech_topics


@dataclass(frozen=True)
class Box:
    label: str                       # track id
    x0: float
    y0: float
    x1: float
    y1: float
    position: Tuple[float, float, float]
    owner: str = ''                  # faces: the person's track id
    gaze: bool = False               # faces: mutual gaze


@dataclass
class RunOutputs:
    persons: Dict[int, List[Box]]    # by frame stamp
    faces: Dict[int, List[Box]]
    transcripts: List[Tuple[int, str]]           # (log time ns, text)
    azimuths: List[Tuple[int, float, float]]     # (stamp ns, degrees, confidence)
    diagnostics: List[Tuple[int, str, Dict[str, str]]]   # (log time ns, name, values)
    counts: Dict[str, int]
    # (log time ns, frame stamp ns) of each person answer: the recorder's clock in bag time
    frame_log: List[Tuple[int, int]] = field(default_factory=list)

    def bag_stamp_at(self, log_ns: int) -> Optional[int]:
        """The stamp of the last frame answered by `log_ns` (recorder clock), in bag time;
        lock-step replay has no fixed offset between the two clocks."""
        index = bisect.bisect_right(self.frame_log, (log_ns, float('inf'))) - 1
        return self.frame_log[index][1] if index >= 0 else None


def _boxes(msg, labels, **extra) -> List[Box]:
    return [Box(str(label), c.x - w / 2, c.y - h / 2, c.x + w / 2, c.y + h / 2,
                (p.x, p.y, p.z), **{k: v[i] for k, v in extra.items()})
            for i, (label, c, w, h, p) in enumerate(zip(labels, msg.centroids, msg.width,
                                                        msg.height, msg.positions))]


def _tracked_boxes(msg) -> List[Box]:
    """Every tracked object of a PersonDetection message (whatever its class)."""
    tracks = tracked_objects(msg, classes=None)
    return [Box(label, *map(float, box), tuple(map(float, position)))
            for label, box, position in zip(tracks.ids, tracks.xyxy, tracks.positions)]


def read_outputs(bag: Path) -> RunOutputs:
    run = RunOutputs({}, {}, [], [], [], {})
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        for connection, log_ns, raw in reader.messages():
            topic = connection.topic
            run.counts[topic] = run.counts.get(topic, 0) + 1
            if topic not in READ_TOPICS:
                continue
            msg = reader.deserialize(raw, connection.msgtype)
            if topic == person_topics.DATA:
                run.persons[stamp_ns(msg.header.stamp)] = _tracked_boxes(msg)
                run.frame_log.append((log_ns, stamp_ns(msg.header.stamp)))
            elif topic == face_topics.DATA:
                run.faces[stamp_ns(msg.header.stamp)] = _boxes(
                    msg, msg.face_label_id, owner=list(msg.person_label_id),
                    gaze=[bool(g) for g in msg.mutual_gaze])
            elif topic == speech_topics.TEXT:
                run.transcripts.append((log_ns, msg.data))
            elif topic == speech_topics.ESTIMATE:
                # each accepted estimate with its confidence, stamped (the unstamped
                # azimuth and confidence topics carry the same pairs)
                run.azimuths.append((stamp_ns(msg.header.stamp), float(msg.azimuth),
                                     float(msg.confidence)))
            elif topic == '/diagnostics':
                for status in msg.status:
                    run.diagnostics.append((log_ns, status.name,
                                            {kv.key: kv.value for kv in status.values}))
    run.azimuths.sort()
    return run


READ_TOPICS = (person_topics.DATA, face_topics.DATA, speech_topics.TEXT,
               speech_topics.ESTIMATE, '/diagnostics')
