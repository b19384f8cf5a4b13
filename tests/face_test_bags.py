"""RGB-D bags for the face node tests: the generator's scenes with turned photos, person
detections from the ground truth played beside the frames, and broken frames.

Bags are written with the generator (scripts/dec_bags) and then rewritten message by
message where a test needs more in them.
"""

from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from dec_bags import face_media as media
from dec_bags import rgbd_scene
from dec_bags.generate import COLOR, BagScenario, write_bag
from dec_bags.typestore import typestore
from person_detection import topics as person_topics

PERSONS = person_topics.DATA
PERSON_TYPE = 'dec_interfaces/msg/PersonDetection'

# turned views of the packaged photos, for the generator's sprites (crops as its own)
TURNED_PHOTOS = {
    # the cameraman mirrored: in profile toward the image's left
    'camera_mirrored': rgbd_scene.Photo(
        lambda: np.ascontiguousarray(np.repeat(media.mirrored(media.cameraman())[:, :, :1],
                                               3, axis=2)), (40, 512, 162, 512), 0.80),
    # the astronaut with her head turned 25 degrees counter-clockwise on screen
    'astronaut_rotated': rgbd_scene.Photo(
        lambda: media.rotated(media.astronaut(), 25, (226, 118))[:, :, ::-1].copy(),
        (0, 512, 15, 375), 0.68),
}


def still_actors(placements: Sequence[tuple], n_frames: int) -> List[rgbd_scene.Actor]:
    """Actors standing still: (id, photo, pixel column of the centre, depth m) each."""
    return [rgbd_scene.Actor(actor_id, photo, [(column, depth)] * n_frames)
            for actor_id, photo, column, depth in placements]


def scene_bag(out_dir: Path, name: str, actors: List[rgbd_scene.Actor],
              compressed: bool = False) -> Path:
    """The generator's bag of `actors`; with `compressed`, JPEG colour and compressedDepth
    beside the raw topics."""
    return write_bag(BagScenario(name, video=rgbd_scene.RgbdScenario(actors)), out_dir,
                     compressed=compressed)


def read_messages(bag: Path) -> Dict[str, list]:
    """{topic: [message, ...]} in log-time order."""
    messages: Dict[str, list] = {}
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        for connection, _time, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                reader.deserialize(raw, connection.msgtype))
    return messages


def rewrite(bag: Path, out: Path, extra: Sequence[tuple] = (),
            change: Optional[Callable[[str, int, object], Optional[object]]] = None) -> Path:
    """Copy `bag` to `out`, adding `extra` (log_ns, topic, msgtype, message) messages and
    passing each message through `change(topic, index_on_topic, message)` when given."""
    store = typestore()
    with AnyReader([Path(bag)], default_typestore=store) as reader:
        recorded = [(log_ns, connection.topic, connection.msgtype,
                     reader.deserialize(raw, connection.msgtype))
                    for connection, log_ns, raw in reader.messages()]
    messages = sorted(recorded + list(extra), key=lambda message: message[0])
    seen: Dict[str, int] = {}
    with Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {}
        for log_ns, topic, msgtype, message in messages:
            index = seen[topic] = seen.get(topic, -1) + 1
            if change is not None:
                message = change(topic, index, message)
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connections[topic], log_ns, store.serialize_cdr(message, msgtype))
    return out


def person_detections(truth: dict, track_ids: Dict[str, str], frames: Sequence[int],
                      stamp_offset_ns: int = 0) -> List[tuple]:
    """PersonDetection messages from the ground truth's visible boxes, as person_detection
    would publish them, logged just before each frame's colour image."""
    types = typestore().types
    extra = []
    for frame in truth['video']['frames']:
        if frame['index'] not in frames:
            continue
        people = [p for p in frame['people'] if p['visible_box'] and p['id'] in track_ids]
        boxes = np.array([p['visible_box'] for p in people], np.float64).reshape(-1, 4)
        stamp = frame['stamp_ns'] + stamp_offset_ns
        header = types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=stamp // 10**9,
                                                       nanosec=stamp % 10**9),
            frame_id=truth['video']['frame_id'])
        point = types['geometry_msgs/msg/Point']
        message = types[PERSON_TYPE](
            header=header, person_label_id=[track_ids[p['id']] for p in people],
            class_names=['person'] * len(people), class_ids=np.zeros(len(people), np.int32),
            confidences=np.full(len(people), 0.9, np.float32),
            centroids=[point(x=(b[0] + b[2]) / 2, y=(b[1] + b[3]) / 2, z=p['depth_m'])
                       for b, p in zip(boxes, people)],
            width=(boxes[:, 2] - boxes[:, 0]).astype(np.float32),
            height=(boxes[:, 3] - boxes[:, 1]).astype(np.float32),
            positions=[point(x=x, y=y, z=z) for x, y, z in (p['position'] for p in people)])
        extra.append((frame['stamp_ns'] + 500, PERSONS, PERSON_TYPE, message))
    return extra


def colour_frames(bag: Path) -> list:
    return read_messages(bag)[COLOR]
