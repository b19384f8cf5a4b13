"""One reader of person_detection's PersonDetection message for every node and tool that
takes it (face_detection, speaker_matching, the ROS4HRI bridge, the bag tools).

Works on any object with the message's fields (the rclpy message, or rosbags' copy), so the
cores and the bag tools use it without rclpy. The message's arrays are parallel; one that
disagrees in length is refused whole (ValueError), never read by a shorter index.
"""

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from dec_common.core.stamps import stamp_ns

PERSON_CLASS = 'person'
FIELDS = ('person_label_id', 'class_names', 'class_ids', 'confidences', 'centroids', 'width',
          'height', 'positions')


@dataclass(frozen=True)
class TrackedObjects:
    """The tracked objects of one message, index i one track."""
    stamp_ns: int
    frame_id: str
    ids: Tuple[str, ...]
    class_names: Tuple[str, ...]
    confidences: np.ndarray   # (n,)
    centres: np.ndarray       # (n, 2) box centres, colour-image pixels
    depths_m: np.ndarray      # (n,) depth of the centre region, 0.0 where none was found
    sizes: np.ndarray         # (n, 2) box width, height in pixels
    positions: np.ndarray     # (n, 3) metres in the colour camera's optical frame, NaN: unknown

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def xyxy(self) -> np.ndarray:
        """(n, 4) boxes as x0, y0, x1, y1 pixels."""
        return np.hstack([self.centres - self.sizes / 2, self.centres + self.sizes / 2])

    def take(self, indices: Sequence[int]) -> 'TrackedObjects':
        index = np.asarray(indices, dtype=np.intp).reshape(-1)
        return TrackedObjects(self.stamp_ns, self.frame_id, tuple(self.ids[i] for i in index),
                            tuple(self.class_names[i] for i in index), self.confidences[index],
                            self.centres[index], self.depths_m[index], self.sizes[index],
                            self.positions[index])


def tracked_objects(message,
                    classes: Optional[Sequence[str]] = (PERSON_CLASS,)) -> TrackedObjects:
    """The tracks of `classes` (None: every class) in a PersonDetection message; ValueError
    naming the lengths when its arrays disagree."""
    lengths = {name: len(getattr(message, name)) for name in FIELDS}
    if len(set(lengths.values())) != 1:
        raise ValueError('arrays of different lengths: ' +
                         ', '.join(f'{name} {size}' for name, size in lengths.items()))
    count = lengths['person_label_id']
    tracks = TrackedObjects(
        stamp_ns(message.header.stamp), message.header.frame_id,
        tuple(str(label) for label in message.person_label_id), tuple(message.class_names),
        np.asarray(message.confidences, np.float64).reshape(count),
        np.array([(c.x, c.y) for c in message.centroids], np.float64).reshape(count, 2),
        np.array([c.z for c in message.centroids], np.float64).reshape(count),
        np.column_stack([np.asarray(message.width, np.float64).reshape(count),
                         np.asarray(message.height, np.float64).reshape(count)]),
        np.array([(p.x, p.y, p.z) for p in message.positions], np.float64).reshape(count, 3))
    if classes is None:
        return tracks
    return tracks.take([i for i, name in enumerate(tracks.class_names) if name in classes])
