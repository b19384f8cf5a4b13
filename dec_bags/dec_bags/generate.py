"""Write the synthetic scenes as rosbag2 MCAP bags, each with its ground truth beside it.

For bag directory <out>/<name>/ the truth is <out>/<name>.truth.json. Generation is
deterministic: the same scenario and seed give the same message contents and stamps.
"""

import argparse
import heapq
import json
import shutil
import struct
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import cv2
import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

from dec_bags import audio_scene, audio_stamps, rgbd_scene
from dec_bags.typestore import typestore
from speech_event import topics as speech_topics
from speech_event.core.speaker_matching import CameraMount
from speech_event.speech_event_parameters import PEPPER_HEAD_CAMERA_TRANSLATION_M

START_NS = 1_700_000_000 * 10**9
CAMERA_FRAME = 'camera_color_optical_frame'
AUDIO_FRAME = 'Head'  # Pepper's head link, the microphones' frame
COLOR = '/camera/color/image_raw'
DEPTH = '/camera/aligned_depth_to_color/image_raw'
COLOR_INFO = '/camera/color/camera_info'
DEPTH_INFO = '/camera/aligned_depth_to_color/camera_info'
COLOR_JPEG = COLOR + '/compressed'
DEPTH_PNG = DEPTH + '/compressedDepth'
AUDIO = speech_topics.MICROPHONE
MSGTYPES = {
    COLOR: 'sensor_msgs/msg/Image', DEPTH: 'sensor_msgs/msg/Image',
    COLOR_INFO: 'sensor_msgs/msg/CameraInfo', DEPTH_INFO: 'sensor_msgs/msg/CameraInfo',
    COLOR_JPEG: 'sensor_msgs/msg/CompressedImage', DEPTH_PNG: 'sensor_msgs/msg/CompressedImage',
    AUDIO: 'naoqi_bridge_msgs/msg/AudioBuffer',
}
# compressed_depth_image_transport's ConfigHeader: int32 format (INV_DEPTH = 0), float32
# depthParam[2]; both parameters stay 0 for 16UC1 images.
COMPRESSED_DEPTH_HEADER = struct.pack('<iff', 0, 0.0, 0.0)

Message = Tuple[int, str, object]  # log time (ns), topic, message


@dataclass
class BagScenario:
    name: str
    video: Optional[rgbd_scene.RgbdScenario] = None
    audio: Optional[audio_scene.AudioScenario] = None
    audio_stamping: str = 'exact'   # audio_stamps.STAMPINGS
    # the actor who says each audio utterance, in order (recorded in the truth)
    speakers: Tuple[str, ...] = field(default_factory=tuple)
    # depth images all 0, no valid depth anywhere (a failed depth stream)
    depth_missing: bool = False

    @property
    def duration_s(self) -> float:
        video_s = self.video.n_frames / self.video.fps if self.video else 0.0
        return max(video_s, self.audio.duration_s if self.audio else 0.0)


def _sample() -> BagScenario:
    """8 s of people walking, with speech from the front and then from the left."""
    audio = audio_scene.AudioScenario(8.0, [
        audio_scene.Utterance('good morning, how are you', 1.0, 0.0),
        audio_scene.Utterance('please follow me', 4.5, 90.0)])
    return BagScenario('sample', rgbd_scene.people_walk(n_frames=120), audio)


def _sample_short() -> BagScenario:
    """The sample's walk in 2 s, with one request from the left: the regression case. The
    audio goes on for 1.5 s after it, so that the utterance's pause (utterance_pause_ms
    after the VAD's lag) is heard out before the bag ends."""
    audio = audio_scene.AudioScenario(3.0, [audio_scene.Utterance('please follow me', 0.5,
                                                                  90.0)])
    return BagScenario('sample_short', rgbd_scene.people_walk(n_frames=30), audio)


# Two people standing at known places in front of the robot, and who says what when.
TWO_SPEAKERS_ACTORS = (('astronaut', 'astronaut', 150.0, 2.0),     # id, photo, column, depth
                       ('grace_hopper', 'grace_hopper', 530.0, 2.4))
# the same two 15 degrees apart (6 and -9 degrees): the matching's tolerance
TWO_SPEAKERS_CLOSE_ACTORS = (('astronaut', 'astronaut', 250.0, 2.0),
                             ('grace_hopper', 'grace_hopper', 420.0, 2.4))
# '' is someone out of view, behind the robot on its right (the mirror image of that
# direction through the microphones' left-right axis, -60 degrees, is far from both people)
TWO_SPEAKERS_TURNS = (('astronaut', 'good morning robot'),
                      ('grace_hopper', 'please follow me to the kitchen'),
                      ('astronaut', 'what time is it now'),
                      ('', 'is anybody there'),
                      ('grace_hopper', 'thank you very much for your help'))
OUT_OF_VIEW_AZIMUTH_DEG = -120.0
TWO_SPEAKERS_FPS = 5.0
PAUSE_BETWEEN_SPEAKERS_S = 1.5


def speaker_azimuth_deg(column: float, depth_m: float,
                        intrinsics: rgbd_scene.Intrinsics) -> float:
    """The head-frame azimuth of a person whose box centre is at `column`, `depth_m` away,
    with speaker_matching's default camera mount (so the scene and the node agree)."""
    position = intrinsics.back_project(column, intrinsics.cy, depth_m)
    x, y, _ = CameraMount(tuple(PEPPER_HEAD_CAMERA_TRANSLATION_M)).to_head([position])[0]
    return float(np.degrees(np.arctan2(y, x)))


def two_speakers(name: str = 'two_speakers',
                 actors: Sequence[Tuple[str, str, float, float]] = TWO_SPEAKERS_ACTORS,
                 depth_missing: bool = False) -> BagScenario:
    """Two people (`actors`: id, photo, pixel column, depth) stand side by side; each
    speaks in turn from where they stand (the speech's azimuth is their place's, through the
    default camera mount), and someone out of view once (speaker ''), in a room with RT60
    0.3 s and Pepper's fan noise."""
    intrinsics = rgbd_scene.Intrinsics()
    azimuths = {actor: speaker_azimuth_deg(column, depth, intrinsics)
                for actor, _, column, depth in actors}
    azimuths[''] = OUT_OF_VIEW_AZIMUTH_DEG
    utterances, end_s = [], 1.0
    for actor, text in TWO_SPEAKERS_TURNS:
        utterances.append(audio_scene.Utterance(text, end_s, azimuths[actor]))
        end_s += len(audio_scene.speak(text)) / audio_scene.FS + PAUSE_BETWEEN_SPEAKERS_S
    duration_s = round(end_s + 0.5, 1)
    # the sound comes from about where each stands (their horizontal distance)
    audio = audio_scene.AudioScenario(duration_s, utterances, rt60_s=0.3,
                                      source_distance_m=2.3)
    n_frames = round(duration_s * TWO_SPEAKERS_FPS)
    video = rgbd_scene.RgbdScenario(
        [rgbd_scene.Actor(actor, photo, [(column, depth)] * n_frames)
         for actor, photo, column, depth in actors], fps=TWO_SPEAKERS_FPS)
    return BagScenario(name, video, audio, audio_stamping='naoqi', depth_missing=depth_missing,
                       speakers=tuple(actor for actor, _ in TWO_SPEAKERS_TURNS))


SCENARIOS: Dict[str, Callable[[], BagScenario]] = {
    'people_walk': lambda: BagScenario('people_walk', video=rgbd_scene.people_walk()),
    'still_people': lambda: BagScenario('still_people', video=rgbd_scene.still_people()),
    'speech_azimuths': lambda: BagScenario('speech_azimuths',
                                           audio=audio_scene.speech_azimuths()),
    'speech_azimuths_reverb': lambda: BagScenario(
        'speech_azimuths_reverb', audio=audio_scene.speech_azimuths(rt60_s=0.4)),
    'speech_around': lambda: BagScenario('speech_around', audio=audio_scene.speech_around()),
    'speech_around_reverb': lambda: BagScenario(
        'speech_around_reverb', audio=audio_scene.speech_around(rt60_s=0.4)),
    'speech_azimuths_reverb_naoqi': lambda: BagScenario(
        'speech_azimuths_reverb_naoqi', audio=audio_scene.speech_azimuths(rt60_s=0.4),
        audio_stamping='naoqi'),
    # Pepper's fan as it is, inside the head (audio_scene.FAN_MODELS), and half that way
    'speech_azimuths_reverb_in_head': lambda: BagScenario(
        'speech_azimuths_reverb_in_head',
        audio=replace(audio_scene.speech_azimuths(rt60_s=0.4), fan_model='in_head')),
    'speech_azimuths_reverb_mixed': lambda: BagScenario(
        'speech_azimuths_reverb_mixed',
        audio=replace(audio_scene.speech_azimuths(rt60_s=0.4), fan_model='mixed')),
    'noise_only': lambda: BagScenario('noise_only', audio=audio_scene.noise_only()),
    'noise_only_in_head': lambda: BagScenario(
        'noise_only_in_head', audio=replace(audio_scene.noise_only(), fan_model='in_head')),
    'asr_utterances': lambda: BagScenario('asr_utterances', audio=audio_scene.asr_utterances()),
    'asr_utterances_naoqi': lambda: BagScenario(
        'asr_utterances_naoqi', audio=audio_scene.asr_utterances(), audio_stamping='naoqi'),
    'real_speech': lambda: BagScenario('real_speech', audio=audio_scene.real_speech(),
                                       audio_stamping='naoqi'),
    'long_utterance': lambda: BagScenario('long_utterance', audio=audio_scene.long_utterance()),
    'silence': lambda: BagScenario('silence', audio=audio_scene.silence()),
    'sample': _sample,
    'sample_short': _sample_short,
    'two_speakers': two_speakers,
    'two_speakers_close': lambda: two_speakers('two_speakers_close', TWO_SPEAKERS_CLOSE_ACTORS),
    # the people's directions from their image bearings only
    'two_speakers_no_depth': lambda: two_speakers('two_speakers_no_depth',
                                                  depth_missing=True),
}


REAL_SPEECH_SCENARIOS = {'real_speech'}


def _header(stamp_ns: int, frame_id: str):
    types = typestore().types
    stamp = types['builtin_interfaces/msg/Time'](sec=stamp_ns // 10**9,
                                                 nanosec=stamp_ns % 10**9)
    return types['std_msgs/msg/Header'](stamp=stamp, frame_id=frame_id)


def _camera_info(header, intr: rgbd_scene.Intrinsics):
    types = typestore().types
    return types['sensor_msgs/msg/CameraInfo'](
        header=header, height=intr.height, width=intr.width, distortion_model='plumb_bob',
        d=np.zeros(5), k=np.array(intr.K).ravel(), r=np.eye(3).ravel(),
        p=np.array(intr.P).ravel(), binning_x=0, binning_y=0,
        roi=types['sensor_msgs/msg/RegionOfInterest'](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))


def _image(header, pixels: np.ndarray, encoding: str):
    return typestore().types['sensor_msgs/msg/Image'](
        header=header, height=pixels.shape[0], width=pixels.shape[1], encoding=encoding,
        is_bigendian=0, step=pixels.strides[0],
        data=np.frombuffer(pixels.tobytes(), np.uint8))


def _compressed(header, fmt: str, data: bytes):
    return typestore().types['sensor_msgs/msg/CompressedImage'](
        header=header, format=fmt, data=np.frombuffer(data, np.uint8))


def _encode(extension: str, pixels: np.ndarray, params: Sequence[int]) -> bytes:
    ok, encoded = cv2.imencode(extension, pixels, list(params))
    assert ok, f'cv2.imencode({extension}) failed'
    return encoded.tobytes()


def _video_messages(video: rgbd_scene.RgbdScenario, seed: int, compressed: bool,
                    truth_frames: List[dict], depth_missing: bool) -> Iterator[Message]:
    """Per frame: camera infos, then depth, then colour, 1 us apart; truth_frames fills up
    as the frames are rendered."""
    for frame in rgbd_scene.render(video, seed):
        if depth_missing:
            frame.depth[:] = 0
        stamp = START_NS + round(frame.index * 1e9 / video.fps)
        header = _header(stamp, CAMERA_FRAME)
        info = _camera_info(header, video.intrinsics)
        messages = [(COLOR_INFO, info), (DEPTH_INFO, info),
                    (DEPTH, _image(header, frame.depth, '16UC1'))]
        if compressed:
            png = _encode('.png', frame.depth, [cv2.IMWRITE_PNG_COMPRESSION, 1])
            messages.append((DEPTH_PNG, _compressed(header, '16UC1; compressedDepth png',
                                                    COMPRESSED_DEPTH_HEADER + png)))
        messages.append((COLOR, _image(header, frame.rgb, 'rgb8')))
        if compressed:
            bgr = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)
            jpeg = _encode('.jpg', bgr, [cv2.IMWRITE_JPEG_QUALITY, 95])
            messages.append((COLOR_JPEG, _compressed(header, 'rgb8; jpeg compressed bgr8', jpeg)))
        truth_frames.append({'index': frame.index, 'stamp_ns': stamp, 'people': frame.people})
        for offset, (topic, message) in enumerate(messages):
            yield stamp + 1000 * offset, topic, message


def _audio_messages(chunks: List[np.ndarray], stamping: str, seed: int) -> Iterator[Message]:
    """Stamped, as naoqi_driver does, with the time they arrive (audio_stamps), and logged
    then."""
    types = typestore().types
    stamps = audio_stamps.arrival_stamps(len(chunks), audio_scene.CHUNK_SAMPLES / audio_scene.FS,
                                         START_NS, stamping, seed)
    for stamp, data in zip(stamps, chunks):
        message = types['naoqi_bridge_msgs/msg/AudioBuffer'](
            header=_header(stamp, AUDIO_FRAME), frequency=audio_scene.FS,
            channel_map=np.array(audio_scene.CHANNEL_MAP, np.uint8), data=data)
        yield stamp, AUDIO, message


def _remove_old_bag(bag: Path) -> None:
    if not bag.exists():
        return
    if not bag.is_dir() or any(p.suffix not in ('.mcap', '.yaml') for p in bag.iterdir()):
        raise FileExistsError(f'{bag} exists and does not look like a bag; not overwriting')
    shutil.rmtree(bag)


def write_bag(scenario: BagScenario, out_dir: Path, seed: int = 0,
              compressed: bool = False) -> Path:
    """Write <out_dir>/<name>/ (MCAP) and <out_dir>/<name>.truth.json; return the bag path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bag = out_dir / scenario.name
    _remove_old_bag(bag)
    streams: List[Iterator[Message]] = []
    topics: List[str] = []
    truth: dict = {'name': scenario.name, 'seed': seed, 'start_ns': START_NS,
                   'duration_s': scenario.duration_s, 'video': None, 'audio': None}
    video_frames: List[dict] = []
    if scenario.video:
        video = scenario.video
        topics += [COLOR_INFO, DEPTH_INFO, DEPTH, COLOR]
        topics += [DEPTH_PNG, COLOR_JPEG] if compressed else []
        truth['video'] = {
            'fps': video.fps, 'n_frames': video.n_frames, 'compressed': compressed,
            'frame_id': CAMERA_FRAME, 'wall_depth_m': video.wall_depth_m,
            'depth_missing': scenario.depth_missing,
            'intrinsics': {'fx': video.intrinsics.fx, 'fy': video.intrinsics.fy,
                           'cx': video.intrinsics.cx, 'cy': video.intrinsics.cy,
                           'width': video.intrinsics.width, 'height': video.intrinsics.height,
                           'K': video.intrinsics.K},
            'actors': [{'id': a.id, 'photo': a.photo,
                        'height_m': rgbd_scene.PHOTOS[a.photo].height_m,
                        'faces_camera': rgbd_scene.PHOTOS[a.photo].faces_camera}
                       for a in video.actors],
            'frames': video_frames,
        }
        streams.append(_video_messages(video, seed, compressed, video_frames,
                                       scenario.depth_missing))
    if scenario.audio:
        audio, audio_truth = audio_scene.synthesize(scenario.audio, seed)
        chunks = audio_scene.naoqi_chunks(audio)
        topics.append(AUDIO)
        for segment, speaker in zip(audio_truth['segments'], scenario.speakers):
            segment['speaker'] = speaker
        truth['audio'] = dict(audio_truth, frame_id=AUDIO_FRAME,
                              channel_map=audio_scene.CHANNEL_MAP,
                              chunk_samples=audio_scene.CHUNK_SAMPLES, n_messages=len(chunks),
                              last_message='padded with zeros',
                              stamping=scenario.audio_stamping,
                              stamps='arrival: message k starts at start_ns + k * '
                                     'chunk_samples / fs')
        streams.append(_audio_messages(chunks, scenario.audio_stamping, seed))
    truth['topics'] = {topic: MSGTYPES[topic] for topic in topics}
    store = typestore()
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {topic: writer.add_connection(topic, MSGTYPES[topic], typestore=store)
                       for topic in topics}
        for log_ns, topic, message in heapq.merge(*streams, key=lambda m: m[0]):
            writer.write(connections[topic], log_ns,
                         store.serialize_cdr(message, MSGTYPES[topic]))
    (out_dir / f'{scenario.name}.truth.json').write_text(json.dumps(truth, indent=1))
    return bag


def _has_data(name: str) -> bool:
    """Whether what the scenario is made of is here (real speech is loaded from ../shared)."""
    return name not in REAL_SPEECH_SCENARIOS or \
        (audio_scene.SPEECH_DEV / 'transcripts.tsv').is_file()


def _size_mb(bag: Path) -> float:
    return sum(p.stat().st_size for p in bag.iterdir()) / 1e6


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='generate_bags', description=__doc__)
    parser.add_argument('--out', type=Path, help='directory for the bags and truth files')
    parser.add_argument('--scenario', action='append', choices=sorted(SCENARIOS),
                        help='scenario to write (repeatable; default: all)')
    parser.add_argument('--compressed', action='store_true',
                        help='also write the compressed and compressedDepth image topics')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--list', action='store_true', help='list the scenarios and exit')
    args = parser.parse_args(argv)
    if args.list:
        for name, factory in SCENARIOS.items():
            print(f'{name}\t' + (f'{factory().duration_s:g} s' if _has_data(name) else
                                 f'needs {audio_scene.SPEECH_DEV}'))
        return 0
    if args.out is None:
        parser.error('--out is required')
    for name in args.scenario or SCENARIOS:
        if not _has_data(name):
            print(f'{name}: skipped, its speech clips are not at {audio_scene.SPEECH_DEV}')
            continue
        started = time.monotonic()
        bag = write_bag(SCENARIOS[name](), args.out, args.seed, args.compressed)
        print(f'{bag}: {time.monotonic() - started:.1f} s, {_size_mb(bag):.1f} MB')
    return 0


if __name__ == '__main__':
    sys.exit(main())
