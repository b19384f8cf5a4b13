"""Inputs that stay silent, named on the console with what the graph carries instead.

A node subscribed to the wrong name hears nothing and says nothing: a driver started as its
own README says publishes elsewhere (naoqi_driver2's `/audio`, rs_launch.py's
`/camera/camera/...`), or the RealSense runs without alignment. After `timeout_s` without a
message, a warning names the topic waited on and every topic of the same type that the graph
does carry, with the way to point the node at it; it repeats every `repeat_s`. The first
message after a warning gets one line saying that it came.

Plain Python: the node gives the times, the graph and the logger.
"""

from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from dec_common.core.drivers import README_TOPICS

Graph = Sequence[Tuple[str, Sequence[str]]]      # (topic, [type names]), as rclpy lists them

# the RealSense's own depth (unaligned): present with align_depth.enable false
REALSENSE_DEPTH_SUFFIX = '/depth/image_rect_raw'
ALIGNED_DEPTH_MARK = 'aligned_depth_to_color'
# image_transport's compressed topics beside a raw one
COMPRESSED_SUFFIXES = ('/compressed', '/compressedDepth')
RAW_IMAGE_TYPE = 'sensor_msgs/msg/Image'
# where a driver started as its own README says publishes each topic the nodes read
README_TOPIC = {topic: readme for topics in README_TOPICS.values()
                for topic, readme in topics.items()}


@dataclass(frozen=True)
class WatchedInput:
    what: str                 # 'audio', 'colour image'
    topic: str
    type_name: str            # 'naoqi_bridge_msgs/msg/AudioBuffer'
    parameter: str = ''       # the parameter that sets the topic, where one does


def silence_warning(watched: WatchedInput, silent_s: float, graph: Graph,
                    other_inputs: Sequence[str] = ()) -> str:
    """'no audio on /naoqi_driver/audio for 5 s; /audio carries
    naoqi_bridge_msgs/msg/AudioBuffer: set microphone_topic or remap'. The node's
    `other_inputs` (colour beside depth, both images) are no candidates."""
    message = f'no {watched.what} on {watched.topic} for {silent_s:.0f} s'
    candidates = sorted(topic for topic, types in graph if watched.type_name in types
                        and topic != watched.topic and topic not in other_inputs)
    raw = watched.topic.rsplit('/', 1)[0]
    if watched.topic.endswith(COMPRESSED_SUFFIXES) and \
            any(topic == raw and RAW_IMAGE_TYPE in types for topic, types in graph):
        return (f'{message}; {raw} is published raw, not compressed: install the driver\'s '
                f'image_transport plugins (image_transport_plugins) or set useCompressed: '
                f'false')
    if ALIGNED_DEPTH_MARK in watched.topic and ALIGNED_DEPTH_MARK not in ' '.join(candidates):
        unaligned = [topic for topic, _ in graph if topic.endswith(REALSENSE_DEPTH_SUFFIX)]
        if unaligned:
            return (f'{message}; aligned depth is off ({unaligned[0]} is published): start '
                    f'the RealSense with align_depth.enable:=true')
    if not candidates:
        return (f'{message}; no other topic of type {watched.type_name} is published: is the '
                f'driver running?')
    readme = README_TOPIC.get(watched.topic)
    if readme in candidates:
        how = (f'{readme} is where its driver publishes it when started as its README says: '
               f'launch with driver_layout:=readme, or ' +
               (f'set {watched.parameter}' if watched.parameter
                else f'remap (--ros-args -r {watched.topic}:={readme})'))
    else:
        how = (f'set {watched.parameter} or remap' if watched.parameter
               else f'remap (--ros-args -r {watched.topic}:={candidates[0]})')
    carried = ', '.join(candidates)
    verb = 'carries' if len(candidates) == 1 else 'carry'
    return f'{message}; {carried} {verb} {watched.type_name}: {how}'


class SilenceWatch:
    """When each watched input last arrived, and what to say about it."""

    def __init__(self, inputs: Sequence[WatchedInput], now: float, timeout_s: float = 5.0,
                 repeat_s: float = 10.0):
        self._inputs = {watched.topic: watched for watched in inputs}
        self._timeout_s = timeout_s
        self._repeat_s = repeat_s
        self._last: Dict[str, float] = dict.fromkeys(self._inputs, now)
        self._warned_at: Dict[str, Optional[float]] = dict.fromkeys(self._inputs)
        self._ever: Dict[str, bool] = dict.fromkeys(self._inputs, False)

    def arrived(self, topic: str, now: float) -> Optional[str]:
        """A message on `topic`: the line to log when it ends a silence that was warned of."""
        self._last[topic] = now
        warned, self._warned_at[topic] = self._warned_at[topic], None
        first, self._ever[topic] = not self._ever[topic], True
        if warned is None:
            return None
        watched = self._inputs[topic]
        return f'{watched.what} on {watched.topic}: {"arriving" if first else "arriving again"}'

    def due(self, now: float, graph: Callable[[], Graph]) -> List[str]:
        """The warnings due now; `graph` is asked only when one is."""
        warnings = []
        for topic, watched in self._inputs.items():
            silent_s = now - self._last[topic]
            warned = self._warned_at[topic]
            if silent_s < self._timeout_s or (warned is not None
                                              and now - warned < self._repeat_s):
                continue
            self._warned_at[topic] = now
            warnings.append(silence_warning(watched, silent_s, graph(), tuple(self._inputs)))
        return warnings
