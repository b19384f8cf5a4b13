"""Make the speech recogniser's noise profile from a recording of the robot's own noise.

    scripts/make_noise_profile --bag BAG [--topic /naoqi_driver/audio] [--channel 0]
    scripts/make_noise_profile --wav FILE [--column 0]
    scripts/make_noise_profile --npy FILE --rate 48000
        [--out speech_event/data/noise_profile.npy]

Record the robot with its fans running and nobody speaking, e.g. 10 s of
`ros2 bag record /naoqi_driver/audio`, or a WAV from the audio_recorder node. The audio is
resampled to the recogniser's 16 kHz and written in the format the denoiser reads
(speech_event/noise_profile.py).
"""

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.io import wavfile
from scipy.signal import resample_poly

from dec_bags.workspace import WORKSPACE
from speech_event import topics as speech_topics
from speech_event.core.audio_input import AudioFormatError, decode_buffer
from speech_event.core.noise_profile import (NoiseProfileError, compute_noise_profile,
                                        save_noise_profile)
from speech_event.core.speech_event_denoiser import BAND_HZ, MAX_NOTCHES, NOTCH_MIN_PROMINENCE_DB

DEFAULT_OUT = WORKSPACE / 'speech_event' / 'data' / 'noise_profile.npy'
PROFILE_RATE = 16000


def read_bag(bag: Path, topic: str, channel: int) -> Tuple[np.ndarray, int]:
    """One microphone (AudioBuffer channel id) of every message on `topic`, joined."""
    from rosbags.highlevel import AnyReader

    from dec_bags.typestore import typestore
    blocks, rate = [], None
    with AnyReader([bag], default_typestore=typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        if not connections:
            raise SystemExit(f'make_noise_profile: {bag} has no topic {topic}')
        for connection, _time, raw in reader.messages(connections=connections):
            message = reader.deserialize(raw, connection.msgtype)
            rate = rate or int(message.frequency)
            try:
                samples = decode_buffer(message.data, message.channel_map, message.frequency,
                                        [channel], rate)
            except AudioFormatError as error:
                print(f'make_noise_profile: message skipped: {error}', file=sys.stderr)
                continue
            blocks.append(samples[0])
    if not blocks:
        raise SystemExit(f'make_noise_profile: no usable audio on {topic} in {bag}')
    return np.concatenate(blocks), rate


def read_wav(path: Path, column: int) -> Tuple[np.ndarray, int]:
    rate, pcm = wavfile.read(path)
    samples = pcm[:, column] if pcm.ndim == 2 else pcm
    if np.issubdtype(samples.dtype, np.integer):
        samples = samples / float(np.iinfo(samples.dtype).max + 1)
    return samples.astype(np.float64), rate


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='make_noise_profile', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument('--bag', type=Path, help='rosbag2 directory with AudioBuffer messages')
    source.add_argument('--wav', type=Path, help='WAV file of the noise')
    source.add_argument('--npy', type=Path, help='.npy array of float samples (full scale 1.0)')
    parser.add_argument('--topic', default=speech_topics.MICROPHONE)
    parser.add_argument('--channel', type=int, default=0,
                        help='AudioBuffer channel id of the microphone (default 0, FRONT_LEFT)')
    parser.add_argument('--column', type=int, default=0, help='WAV channel index (default 0)')
    parser.add_argument('--rate', type=int, help='sample rate of the --npy samples (Hz)')
    parser.add_argument('--out', type=Path, default=DEFAULT_OUT,
                        help=f'profile to write (default {DEFAULT_OUT.relative_to(WORKSPACE)})')
    args = parser.parse_args(argv)
    if args.bag:
        samples, rate = read_bag(args.bag, args.topic, args.channel)
    elif args.wav:
        samples, rate = read_wav(args.wav, args.column)
    else:
        if not args.rate:
            parser.error('--npy needs --rate')
        samples, rate = np.load(args.npy).astype(np.float64).ravel(), args.rate
    samples = resample_poly(samples - samples.mean(), PROFILE_RATE, rate)
    try:
        profile = compute_noise_profile(samples, PROFILE_RATE)
    except NoiseProfileError as error:
        raise SystemExit(f'make_noise_profile: {error}') from None
    save_noise_profile(profile, args.out)
    level = 20 * np.log10(np.sqrt(np.mean(samples ** 2)) + 1e-12)
    tones = profile.tonal_peaks(NOTCH_MIN_PROMINENCE_DB, *BAND_HZ, MAX_NOTCHES)
    print(f'{args.out}: {len(samples) / PROFILE_RATE:.1f} s of noise at {level:.1f} dBFS; '
          f'tones (notched) at {", ".join(f"{f:.0f}" for f in sorted(tones))} Hz')
    return 0


if __name__ == '__main__':
    sys.exit(main())
