"""Audio of Pepper's four head microphones: espeak-ng speech, or real recorded speech
(../shared/data/speech_dev), in a pyroomacoustics shoebox room, mixed with Pepper's recorded
fan noise, with the speech segments as ground truth.

Signals are float arrays [4, n] whose rows follow MICROPHONES; azimuths are REP-103 degrees,
counter-clockwise from the robot's forward x axis (90 = left, -90 = right).
"""

import csv
import functools
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pyroomacoustics as pra
import yaml
from scipy.io import wavfile
from scipy.signal import resample_poly

from dec_bags.workspace import WORKSPACE

FS = 48000
CHUNK_SAMPLES = 4096  # samples per channel in one /naoqi_driver/audio message
# AudioBuffer.CHANNEL_* ids in the order naoqi_driver interleaves them.
CHANNEL_MAP = [3, 5, 0, 2]
# Pepper's microphone geometry, shared with the speech_event nodes.
GEOMETRY_PATH = WORKSPACE / 'speech_event' / 'data' / 'pepper_microphones.yaml'


def _load_microphones() -> Tuple[Dict[str, Tuple[float, ...]], Dict[str, int]]:
    """Positions (head frame, metres: x forward, y left) and channel ids by name, in
    CHANNEL_MAP order."""
    entries = yaml.safe_load(GEOMETRY_PATH.read_text())['microphones']
    by_channel = {entry['channel']: name for name, entry in entries.items()}
    names = [by_channel[channel] for channel in CHANNEL_MAP]
    return ({name: tuple(entries[name]['position']) for name in names},
            {name: entries[name]['channel'] for name in names})


# MICROPHONES' order is the row order of every [4, n] array here, and naoqi_driver's
# interleaving order.
MICROPHONES, NAOQI_CHANNEL = _load_microphones()

# Speech is scaled to this RMS (over its segments, mean over microphones), noise to snr_db
# below it: at 10 dB the fan sits at about -40 dBFS, its level in the recording.
SPEECH_RMS_DBFS = -30.0
FAN_NOISE_PATH = WORKSPACE.parent / 'shared/data/pepper_fan_noise_48k_1s.npy'
FAN_HZ = 185.0
SILENCE_THRESHOLD = 0.01  # of the peak: where espeak's waveform starts and ends
# Real English speech by several speakers, with reference transcripts (see its README).
SPEECH_DEV = WORKSPACE.parent / 'shared/data/speech_dev'
# Where a recording's speech starts and ends: 10 ms frames within this of its loudest.
RECORDED_SPEECH_RANGE_DB = 35.0


@dataclass(frozen=True)
class Utterance:
    text: str
    onset_s: float  # when its first non-silent sample leaves the source
    azimuth_deg: float
    recording: Optional[str] = None  # a clip in SPEECH_DEV saying `text`; None: espeak-ng
    voice: str = 'en-us'             # the espeak-ng voice (`espeak-ng --voices=en`)


@dataclass
class AudioScenario:
    duration_s: float
    utterances: List[Utterance]
    snr_db: Optional[float] = 10.0  # None: no noise
    # FAN_MODELS: how the fan reaches the microphones
    fan_model: str = 'copies'
    rt60_s: Optional[float] = None  # None: anechoic
    room_dim_m: Tuple[float, float, float] = (7.0, 6.0, 3.0)
    # The microphones' centroid; the robot's axes are the room's (it faces +x).
    array_centre_m: Tuple[float, float, float] = (3.5, 3.0, 1.2)
    source_distance_m: float = 1.5
    source_height_m: float = 1.5


@functools.lru_cache(maxsize=None)
def speak(text: str, voice: str = 'en-us') -> np.ndarray:
    """espeak-ng's rendering of text at FS in `voice`, trimmed to its non-silent part."""
    with tempfile.TemporaryDirectory() as tmp:
        wav = Path(tmp) / 'out.wav'
        subprocess.run(['espeak-ng', '-v', voice, '-s', '160', '-w', str(wav), text],
                       check=True, capture_output=True)
        rate, pcm = wavfile.read(wav)
    speech = resample_poly(pcm.astype(np.float64) / 32768.0, FS, rate)
    loud = np.flatnonzero(np.abs(speech) >= SILENCE_THRESHOLD * np.abs(speech).max())
    return speech[loud[0]:loud[-1] + 1]


@functools.lru_cache(maxsize=None)
def recorded(name: str) -> np.ndarray:
    """The SPEECH_DEV clip `name` at FS, trimmed to its speech (RECORDED_SPEECH_RANGE_DB)."""
    rate, pcm = wavfile.read(SPEECH_DEV / name)
    speech = pcm.astype(np.float64)
    speech /= 32768.0 if pcm.dtype == np.int16 else 1.0
    frame = rate // 100
    levels = np.sqrt(np.mean(speech[:len(speech) // frame * frame].reshape(-1, frame) ** 2,
                             axis=1))
    loud = np.flatnonzero(levels >= levels.max() * 10 ** (-RECORDED_SPEECH_RANGE_DB / 20))
    speech = speech[loud[0] * frame:(loud[-1] + 1) * frame]
    return resample_poly(speech, FS, rate)


def recorded_transcripts() -> Dict[str, str]:
    """SPEECH_DEV's reference transcripts by clip name."""
    with open(SPEECH_DEV / 'transcripts.tsv', newline='') as table:
        return {row['file']: row['reference_text']
                for row in csv.DictReader(table, delimiter='\t')}


def _source_signal(utterance: Utterance) -> np.ndarray:
    return (recorded(utterance.recording) if utterance.recording
            else speak(utterance.text, utterance.voice))


def microphone_positions() -> np.ndarray:
    """[4, 3] head-frame positions in MICROPHONES order."""
    return np.array(list(MICROPHONES.values()))


def _room(scenario: AudioScenario) -> Tuple[pra.ShoeBox, int]:
    if scenario.rt60_s is None:
        room = pra.ShoeBox(scenario.room_dim_m, fs=FS, max_order=0)
        max_order = 0
    else:
        absorption, max_order = pra.inverse_sabine(scenario.rt60_s, scenario.room_dim_m)
        room = pra.ShoeBox(scenario.room_dim_m, fs=FS, materials=pra.Material(absorption),
                           max_order=max_order)
    mics = microphone_positions()
    offsets = mics[:, :2] - mics[:, :2].mean(axis=0)
    centre = np.array(scenario.array_centre_m)
    room.add_microphone_array(np.column_stack([centre[:2] + offsets,
                                               np.full(len(mics), centre[2])]).T)
    return room, max_order


def source_position(scenario: AudioScenario, azimuth_deg: float) -> np.ndarray:
    az = np.radians(azimuth_deg)
    x, y, _ = scenario.array_centre_m
    d = scenario.source_distance_m
    return np.array([x + d * np.cos(az), y + d * np.sin(az), scenario.source_height_m])


# How Pepper's fan reaches the four microphones: 'copies', the recording at each microphone
# from its own random offset (incoherent across the array, as every bag before 2026-12-21);
# 'in_head', one copy radiated from a point inside the head (FAN_POSITION_M), as the real
# fan is: coherent, from a fixed place; 'mixed', half the power each way.
FAN_MODELS = ('copies', 'in_head', 'mixed')
# Head frame (x forward, y left, z up; the microphones' frame): behind and below the
# array's centre (../shared/research/array-front-end.md).
FAN_POSITION_M = (-0.05, 0.0, 0.15)


def _radiated(signal: np.ndarray, source_m, positions_m: np.ndarray) -> np.ndarray:
    """A point source's free-field signal at each position, [positions, n]: delayed by
    distance / c (fractional, in the frequency domain) and attenuated as 1 / distance."""
    distances = np.linalg.norm(positions_m - np.asarray(source_m), axis=1)
    n = len(signal)
    omega = 2 * np.pi * np.fft.rfftfreq(n, 1 / FS)
    delays = distances / pra.constants.get('c')
    spectra = np.fft.rfft(signal)[None] * np.exp(-1j * omega[None] * delays[:, None])
    return np.fft.irfft(spectra, n) * (distances.min() / distances)[:, None]


def _fan_noise(n: int, rng: np.random.Generator, path: Path,
               model: str = 'copies') -> Tuple[np.ndarray, str]:
    """[4, n] fan noise of unit RMS (over all microphones) as FAN_MODELS `model` says, made
    of the recording looped from random offsets, or of harmonics of FAN_HZ plus faint pink
    noise when it is missing."""
    if model not in FAN_MODELS:
        raise ValueError(f'fan model {model!r}: one of {FAN_MODELS}')
    if path.is_file():
        fan = np.load(path)
        fan = fan - fan.mean()

        def one_fan():
            return fan[(np.arange(n) + rng.integers(len(fan))) % len(fan)]
        kind = 'pepper_fan'
    else:
        def one_fan():
            return _synthetic_fan(n, rng)
        kind = 'synthetic_fan'

    def unit(noise):
        return noise / np.sqrt(np.mean(noise ** 2))

    copies = unit(np.stack([one_fan() for _ in MICROPHONES]))
    if model == 'copies':
        return copies, kind
    in_head = unit(_radiated(one_fan(), FAN_POSITION_M, microphone_positions()))
    if model == 'in_head':
        return in_head, f'{kind}_in_head'
    return unit(copies + in_head), f'{kind}_mixed'


def _synthetic_fan(n: int, rng: np.random.Generator) -> np.ndarray:
    t = np.arange(n) / FS
    row = np.zeros(n)
    for k in range(1, 11):
        row += np.sin(2 * np.pi * k * FAN_HZ * t + rng.uniform(0, 2 * np.pi)) / k
    spectrum = np.fft.rfft(rng.standard_normal(n))
    spectrum /= np.sqrt(np.maximum(np.fft.rfftfreq(n, 1 / FS), 1.0))
    pink = np.fft.irfft(spectrum, n)
    return row + 0.3 * pink * row.std() / pink.std()


def synthesize(scenario: AudioScenario, seed: int = 0,
               fan_noise_path: Path = FAN_NOISE_PATH) -> Tuple[np.ndarray, dict]:
    """The microphone signals (float32 [4, n], full scale 1.0) and their ground truth."""
    n = round(scenario.duration_s * FS)
    room, max_order = _room(scenario)
    c = pra.constants.get('c')
    segments = []
    speech_mask = np.zeros(n, bool)
    for u in scenario.utterances:
        speech = _source_signal(u)
        onset = round(u.onset_s * FS)
        position = source_position(scenario, u.azimuth_deg)
        # Half a sample, so that pyroomacoustics' floor() puts the onset on sample `onset`.
        room.add_source(position, signal=speech, delay=(onset + 0.5) / FS)
        delay = np.linalg.norm(position - np.array(scenario.array_centre_m)) / c
        start, end = onset / FS + delay, (onset + len(speech)) / FS + delay
        segments.append({'text': u.text, 'start_s': float(round(start, 6)),
                         'end_s': float(round(end, 6)),
                         'azimuth_deg': u.azimuth_deg})
        speech_mask[round(start * FS):round(end * FS)] = True
    audio = np.zeros((len(MICROPHONES), n))
    if scenario.utterances:
        room.simulate()
        # Drop the fractional-delay filter's latency, so sample 0 is time 0 at the source.
        simulated = room.mic_array.signals[:, pra.constants.get('frac_delay_length') // 2:]
        audio[:, :min(n, simulated.shape[1])] = simulated[:, :n]
        speech_rms = np.sqrt(np.mean(audio[:, speech_mask] ** 2))
        audio *= 10 ** (SPEECH_RMS_DBFS / 20) / speech_rms
    noise_kind = None
    if scenario.snr_db is not None:
        noise, noise_kind = _fan_noise(n, np.random.default_rng(seed), fan_noise_path,
                                       scenario.fan_model)
        audio += noise * 10 ** ((SPEECH_RMS_DBFS - scenario.snr_db) / 20)
    truth = {
        'fs': FS,
        'duration_s': scenario.duration_s,
        'n_samples': n,
        'microphones': MICROPHONES,
        'speech_rms_dbfs': SPEECH_RMS_DBFS if scenario.utterances else None,
        'snr_db': scenario.snr_db,
        'noise': noise_kind,
        'room': {
            'dim_m': list(scenario.room_dim_m),
            'array_centre_m': list(scenario.array_centre_m),
            'robot_faces': '+x',
            'rt60_s': scenario.rt60_s,
            'max_order': max_order,
            'source_distance_m': scenario.source_distance_m,
            'source_height_m': scenario.source_height_m,
            'speed_of_sound_m_s': c,
        },
        'segments': segments,
    }
    return audio.astype(np.float32), truth


def naoqi_chunks(audio: np.ndarray) -> List[np.ndarray]:
    """int16 AudioBuffer payloads: CHUNK_SAMPLES frames each, interleaved in CHANNEL_MAP
    order ([RL0, RR0, FL0, FR0, RL1, ...]); the last one is padded with zeros."""
    names = list(MICROPHONES)
    by_id = {NAOQI_CHANNEL[name]: names.index(name) for name in names}
    ordered = audio[[by_id[channel] for channel in CHANNEL_MAP]]
    pcm = np.clip(np.rint(ordered * 32767.0), -32768, 32767).astype(np.int16)
    n_chunks = -(-pcm.shape[1] // CHUNK_SAMPLES)
    padded = np.zeros((pcm.shape[0], n_chunks * CHUNK_SAMPLES), np.int16)
    padded[:, :pcm.shape[1]] = pcm
    return [padded[:, k * CHUNK_SAMPLES:(k + 1) * CHUNK_SAMPLES].T.reshape(-1)
            for k in range(n_chunks)]


def _spaced(phrases: Sequence[Tuple[str, float]], first_onset_s: float,
            period_s: float) -> List[Utterance]:
    return [Utterance(text, first_onset_s + k * period_s, az)
            for k, (text, az) in enumerate(phrases)]


def speech_azimuths(rt60_s: Optional[float] = None) -> AudioScenario:
    """Five short sentences from all around, one every 2.5 s (each is under 1.5 s long)."""
    phrases = [('hello robot', 0.0), ('please follow me', 90.0), ('what time is it', 180.0),
               ('turn around', -90.0), ('where are you', 45.0)]
    return AudioScenario(13.0, _spaced(phrases, 1.0, 2.5), rt60_s=rt60_s)


AROUND_PHRASES = ('hello robot', 'please follow me', 'what time is it', 'turn around',
                  'where are you', 'come here', 'look at me', 'good morning', 'stop please',
                  'how are you', 'i am over here', 'can you hear me')


def speech_around(n_directions: int = 12, rt60_s: Optional[float] = None,
                  first_azimuth_deg: float = 15.0) -> AudioScenario:
    """One sentence from each of `n_directions` azimuths evenly spaced all around, one
    every 2 s; the default directions (15, 45, ... degrees) lie between the points of a
    10-degree grid, the hardest case for a grid search."""
    step = 360.0 / n_directions
    phrases = [(AROUND_PHRASES[k % len(AROUND_PHRASES)],
                float(180.0 - (180.0 - first_azimuth_deg - k * step) % 360.0))
               for k in range(n_directions)]
    return AudioScenario(1.0 + 2.0 * n_directions, _spaced(phrases, 0.5, 2.0), rt60_s=rt60_s)


def noise_only(duration_s: float = 3.0) -> AudioScenario:
    """Fan noise alone, at the level it has under speech at 10 dB SNR."""
    return AudioScenario(duration_s, [])


# Requests to a receptionist robot, 1.5 to 4.5 s when spoken: the speech recognition set.
ASR_SENTENCES = (
    'good morning how are you today', 'please follow me to the kitchen',
    'can you help me find the kitchen', 'please bring me a glass of water from the table',
    'i would like to know where the nearest exit is',
    'could you tell me more about the exhibition in the main hall',
    'the meeting has been moved to the large room on the second floor',
    'when you are finished please come back and wait next to the door by the stairs',
    'turn left at the end of the corridor', 'thank you very much for your help',
    'my friend is waiting outside in the garden', 'show me the way to the library please',
)
LONG_SENTENCE = ('good afternoon and welcome to the science museum where you can see the '
                 'oldest telescope in the country the famous collection of butterflies from '
                 'the mountains and a model of the first train that ever ran along the coast '
                 'between the two largest cities')


def _one_after_another(texts: Sequence[str], first_onset_s: float, pause_s: float,
                       azimuths_deg: Sequence[float]) -> Tuple[List[Utterance], float]:
    """Utterances with `pause_s` of silence between them; also the time after the last."""
    utterances, onset = [], first_onset_s
    for k, text in enumerate(texts):
        utterances.append(Utterance(text, onset, azimuths_deg[k % len(azimuths_deg)]))
        onset += len(speak(text)) / FS + pause_s
    return utterances, onset


# SPEECH_DEV's clips as turns: the first two are one sentence of one reading ("He was not an
# ill-disposed young man, unless to be rather cold-hearted ..."), said with a natural pause.
REAL_SPEECH_TURNS = (
    ('librivox_sense_and_sensibility_01_austen_64kb-0880.wav',
     'librivox_sense_and_sensibility_01_austen_64kb-0890.wav'),
    ('cmu_arctic_us_aew_a0001.wav',),
    ('librivox_sense_and_sensibility_01_austen_64kb-0930.wav',),
    ('cmu_arctic_us_axb_a0005.wav',),
    ('cmu_arctic_us_aew_a0002.wav',),
    ('cmu_arctic_unknown-speaker_a0010_from_pyroomacoustics_nb.wav',),
)
REAL_SPEECH_AZIMUTHS = (30.0, -60.0, 120.0, 0.0, -150.0, 75.0)
# a comma's pause; as the VAD hears it, longer than min_silence_duration_ms
PAUSE_IN_TURN_S = 0.3
PAUSE_BETWEEN_TURNS_S = 2.0


def real_speech(snr_db: float = 15.0, rt60_s: float = 0.3) -> AudioScenario:
    """SPEECH_DEV's seven real clips by four speakers, one turn after another from all around
    the robot, in a room with Pepper's fan noise: the conditions of issue 13's measurements.
    Each clip is a ground-truth segment; one turn joins two clips with a natural pause."""
    references = recorded_transcripts()
    utterances, onset = [], 1.0
    for turn, azimuth in zip(REAL_SPEECH_TURNS, REAL_SPEECH_AZIMUTHS):
        for k, name in enumerate(turn):
            onset += PAUSE_IN_TURN_S if k else 0.0
            utterances.append(Utterance(references[name], onset, azimuth, recording=name))
            onset += len(recorded(name)) / FS
        onset += PAUSE_BETWEEN_TURNS_S
    return AudioScenario(round(onset, 1), utterances, snr_db=snr_db, rt60_s=rt60_s)


def asr_utterances(snr_db: Optional[float] = 10.0, pause_s: float = 2.0) -> AudioScenario:
    """ASR_SENTENCES from in front of the robot (0, +30, -30 degrees), `pause_s` apart:
    a pause long enough to end every segment, and a stretch of noise alone each time."""
    utterances, end_s = _one_after_another(ASR_SENTENCES, 1.0, pause_s, (0.0, 30.0, -30.0))
    return AudioScenario(round(end_s, 1), utterances, snr_db=snr_db)


# Requests naming the robot, people and places of a deployment: what `hotwords` is for.
NAMED_REQUESTS = (
    'pepper please take me to the kigali room', 'ask amara to meet me at the reception',
    'pepper where is the nyerere library', 'please tell kwame that his taxi is here',
    'take me to the mandela hall pepper', 'is doctor okonkwo in her office today',
)
NAMED_REQUEST_HOTWORDS = 'Pepper, Kigali, Amara, Nyerere, Kwame, Mandela, Okonkwo'


def named_requests(snr_db: Optional[float] = 10.0) -> AudioScenario:
    """NAMED_REQUESTS from in front of the robot, 2 s apart, in Pepper's fan noise."""
    utterances, end_s = _one_after_another(NAMED_REQUESTS, 1.0, 2.0, (0.0, 30.0, -30.0))
    return AudioScenario(round(end_s, 1), utterances, snr_db=snr_db)


def long_utterance() -> AudioScenario:
    """One sentence of about 12 s without a pause: longer than a segment may be (10 s)."""
    utterances, end_s = _one_after_another([LONG_SENTENCE], 1.0, 1.5, (0.0,))
    return AudioScenario(round(end_s, 1), utterances)


def silence(duration_s: float = 3.0) -> AudioScenario:
    """Digital silence: no speech, no noise (a muted or disconnected microphone)."""
    return AudioScenario(duration_s, [], snr_db=None)
