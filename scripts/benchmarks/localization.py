"""Speech localization accuracy and cost: the node's SRP-PHAT against pyroomacoustics' own.

    scripts/bench localization [--directions 12] [--seed 0] [--freq-range MIN MAX]
                               [--real-seeds 2] [--no-replay]

Sentences from `--directions` azimuths evenly around Pepper's array (15, 45, ... degrees:
between the points of the default 10-degree grid), in an anechoic and in a reverberant room
(RT60 0.4 s), both with Pepper's fan noise at 10 dB SNR. Every window the node could analyse
(num_chunks_for_localization messages, stepping one message) that lies at least half inside
a sentence is localised by

  - `node`: speech_event.core.srp_phat with the packaged configuration (as the node runs it);
  - `pra_default`: `pra.doa.algorithms['SRP']` with its default settings (360-point grid,
    500-4000 Hz), on pyroomacoustics' own STFT;
  - `pra_node_settings`: the same at the node's grid size and band.

Then the node itself (a process, through scripts/replay at recorded speed) on the
reverberant sentences twice: stamped exactly on arrival (the baseline) and as naoqi_driver
stamps them (arrival with jitter and late bursts, dec_bags.audio_stamps): the estimates it
publishes in each, how far the naoqi run's stamps are from the baseline's (the sound's
time), and the discontinuities it reported (`--no-replay` skips this).

Against Pepper's own fan (`robot_noise_real_speech`): the real-speech scenario (the 7 clips
of ../shared/data/speech_dev all around, RT60 0.3 s, fan at 15 dB) with each fan model
(copies per microphone, a point inside the head, half of each), streamed through the node's
pipeline (speech gate, windows every 0.5 s, whitened SRP-PHAT, smoothing) and through the
spec's plain SRP-PHAT: MAE, share of speech windows published, share of fan-only windows
given an estimate, ms per estimate and per message in the gate.

Prints one JSON line: per room the azimuth mean absolute error (degrees) over all windows,
the front-back confusion rate (estimate nearer the truth mirrored through the left-right
axis; sources within 10 degrees of that axis left out), and for the node also the share of
windows it publishes (confidence at or above the threshold) and their error; the compute
time per estimate (median, ms); and the share of noise-only windows the node publishes.
"""

import argparse
import json
import os
import subprocess
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyroomacoustics as pra
import yaml

from dec_bags import audio_scene
from dec_bags.dds_isolation import private_domain
from dec_bags.generate import BagScenario, write_bag
from dec_bags.typestore import typestore
from dec_common.core.stamps import stamp_ns
from speech_event import topics as speech_topics
from speech_event.core.microphone_array import load_microphone_array
from speech_event.core.noise_covariance import NoiseCovariance
from speech_event.core.robot_noise_doa import MIN_SPEECH_CHUNKS, SpeechGate, WhitenedSrp
from speech_event.core.speech_recognition_setup import load_vad
from speech_event.core.srp_phat import Localizer, SrpPhat, SrpPhatSettings, wrap_degrees

CONFIG = audio_scene.WORKSPACE / 'speech_event' / 'config' / 'speech_event_configuration.yaml'


def node_config() -> dict:
    return yaml.safe_load(CONFIG.read_text())['speech_localization']['ros__parameters']


def speech_windows(audio: np.ndarray, truth: dict, n_chunks: int):
    """(window [4, n], true azimuth) for each window at least half inside a sentence."""
    length = n_chunks * audio_scene.CHUNK_SAMPLES
    for start in range(0, audio.shape[1] - length + 1, audio_scene.CHUNK_SAMPLES):
        begin_s, end_s = start / audio_scene.FS, (start + length) / audio_scene.FS
        for segment in truth['segments']:
            inside = min(end_s, segment['end_s']) - max(begin_s, segment['start_s'])
            if inside >= 0.5 * (end_s - begin_s):
                yield audio[:, start:start + length], segment['azimuth_deg']


def all_windows(audio: np.ndarray, n_chunks: int):
    length = n_chunks * audio_scene.CHUNK_SAMPLES
    for start in range(0, audio.shape[1] - length + 1, audio_scene.CHUNK_SAMPLES):
        yield audio[:, start:start + length]


def scores(estimates, truths) -> dict:
    estimates, truths = np.array(estimates), np.array(truths)
    errors = np.abs(wrap_degrees(estimates - truths))
    off_axis = np.abs(np.abs(truths) - 90.0) > 10.0
    mirrored = np.abs(wrap_degrees(estimates - (180.0 - truths)))
    confused = (mirrored < errors) & off_axis
    return {'mae_deg': round(float(errors.mean()), 2),
            'front_back_confusion': round(float(confused.sum() / off_axis.sum()), 4),
            'windows': int(len(errors))}


class NodeEstimator:
    def __init__(self, positions: np.ndarray, config: dict):
        self.srp = SrpPhat(positions, SrpPhatSettings(
            config['sample_rate'], config['nfft'], config['angular_resolution'],
            config['freq_range_min'], config['freq_range_max'], config['speed_of_sound']))

    def __call__(self, window: np.ndarray):
        estimate = self.srp.locate(window)
        return estimate.azimuth_deg, estimate.confidence


class PyroomacousticsEstimator:
    def __init__(self, positions: np.ndarray, config: dict, node_settings: bool):
        self.nfft = config['nfft']
        options = {}
        self.band = {}
        if node_settings:
            options['azimuth'] = np.radians(np.arange(config['angular_resolution'])
                                            * 360.0 / config['angular_resolution'])
            self.band = {'freq_range': [config['freq_range_min'], config['freq_range_max']]}
        self.doa = pra.doa.algorithms['SRP'](positions.T, config['sample_rate'], self.nfft,
                                             **options)

    def __call__(self, window: np.ndarray):
        spectra = pra.transform.stft.analysis(window.T, self.nfft, self.nfft // 2,
                                              win=pra.hann(self.nfft)).transpose(2, 1, 0)
        self.doa.locate_sources(spectra, **self.band)
        return float(wrap_degrees(np.degrees(self.doa.azimuth_recon[0]))), None


def evaluate(estimator, windows, threshold=None) -> dict:
    estimates, truths, confidences, seconds = [], [], [], []
    for window, truth in windows:
        started = time.perf_counter()
        azimuth, confidence = estimator(window)
        seconds.append(time.perf_counter() - started)
        estimates.append(azimuth)
        truths.append(truth)
        confidences.append(confidence)
    result = scores(estimates, truths)
    if threshold is not None:
        published = np.array(confidences) >= threshold
        result['published_share'] = round(float(published.mean()), 3)
        if published.any():
            result['published_mae_deg'] = scores(np.array(estimates)[published],
                                                 np.array(truths)[published])['mae_deg']
    return result, seconds


def stream_localize(audio: np.ndarray, truth: dict, config: dict, positions: np.ndarray,
                    rows, robot_noise: bool) -> dict:
    """The node's pipeline over a stream, as it runs it: every message through the speech
    gate, a window every 1 / update_rate_hz s, the localizer with smoothing; `robot_noise`
    False: the spec's plain SRP-PHAT, ungated. Scored as the node's output: MAE over the
    windows at least half inside a sentence, their share published, and the windows of fan
    alone (not touching a sentence or its 0.3 s tail) that got an estimate."""
    settings = SrpPhatSettings(config['sample_rate'], config['nfft'],
                               config['angular_resolution'], config['freq_range_min'],
                               config['freq_range_max'], config['speed_of_sound'])
    srp = SrpPhat(positions, settings)
    whitened = WhitenedSrp(srp, positions, NoiseCovariance(
        len(positions), config['nfft'], config['sample_rate'],
        config['array_noise_time_constant_s'])) if robot_noise else None
    localizer = Localizer(srp, config['intensity_threshold'], config['confidence_threshold'],
                          config['smoothing_window'] if config['enable_smoothing'] else None,
                          whitened)
    gate = SpeechGate(load_vad(), config['sample_rate'], config['speech_gate_threshold']) \
        if robot_noise else None
    gate_row = rows.index(list(audio_scene.MICROPHONES).index('FRONT_LEFT'))
    pcm = (np.clip(np.rint(audio * 32767.0), -32768, 32767) / 32768.0).astype(np.float32)
    message = audio_scene.CHUNK_SAMPLES
    n_chunks = config['num_chunks_for_localization']
    step = round(config['sample_rate'] / config['update_rate_hz'] / message)
    speech_chunks, results, seconds, gate_seconds = [], [], [], []
    for m in range(pcm.shape[1] // message):
        if gate is not None:
            started = time.perf_counter()
            speech_chunks.append(gate.push(pcm[gate_row, m * message:(m + 1) * message]))
            gate_seconds.append(time.perf_counter() - started)
        first = m + 1 - n_chunks
        if first < 0 or first % step:
            continue
        speech = sum(speech_chunks[-n_chunks:]) >= MIN_SPEECH_CHUNKS if gate else None
        started = time.perf_counter()
        result = localizer.process(pcm[:, first * message:(m + 1) * message], True, speech)
        if result.verdict not in ('quiet', 'no_speech'):
            seconds.append(time.perf_counter() - started)
        results.append((first * message / audio_scene.FS, (m + 1) * message / audio_scene.FS,
                        result))
    errors, speech_windows, fan_windows, fan_estimates = [], 0, 0, 0
    for begin_s, end_s, result in results:
        inside = [s for s in truth['segments']
                  if min(end_s, s['end_s']) - max(begin_s, s['start_s']) >= (end_s - begin_s) / 2]
        if inside:
            speech_windows += 1
            if result.verdict == 'accepted':
                errors.append(abs(float(wrap_degrees(result.azimuth_deg
                                                     - inside[0]['azimuth_deg']))))
        elif not any(min(end_s, s['end_s'] + 0.3) > max(begin_s, s['start_s'])
                     for s in truth['segments']):
            fan_windows += 1
            fan_estimates += result.verdict == 'accepted'
    return {'mae_deg': round(float(np.mean(errors)), 2) if errors else None,
            'speech_windows_published': round(len(errors) / max(speech_windows, 1), 3),
            'fan_only_windows_with_estimate': round(fan_estimates / max(fan_windows, 1), 3),
            'fan_only_windows': fan_windows,
            'ms_per_estimate': round(1e3 * float(np.median(seconds)), 2) if seconds else None,
            'speech_gate_ms_per_message': round(1e3 * float(np.median(gate_seconds)), 3)
            if gate_seconds else None}


def robot_noise(config: dict, positions: np.ndarray, rows, seeds: int) -> dict:
    """The real-speech scenario (RT60 0.3 s, 15 dB) with each fan model, `seeds` draws: the
    node against the spec's plain SRP-PHAT (mean over the draws)."""
    report = {}
    for fan_model in audio_scene.FAN_MODELS:
        runs = {'node': [], 'plain_srp_phat': []}
        for seed in range(seeds):
            audio, truth = audio_scene.synthesize(
                replace(audio_scene.real_speech(), fan_model=fan_model), seed=seed)
            for name, robot in (('node', True), ('plain_srp_phat', False)):
                runs[name].append(stream_localize(audio[rows], truth, config, positions, rows,
                                                  robot))
        report[fan_model] = {name: {key: round(float(np.mean([r[key] for r in results])), 3)
                                    if all(r[key] is not None for r in results) else None
                                    for key in results[0] if key != 'fan_only_windows'}
                             | {'fan_only_windows': sum(r['fan_only_windows']
                                                        for r in results)}
                             for name, results in runs.items()}
    return report


def replayed_estimates(bag: Path, out: Path):
    """The node's (stamp ns, azimuth) estimates and its last diagnostics for `bag`."""
    from rosbags.highlevel import AnyReader
    result = subprocess.run(
        [str(audio_scene.WORKSPACE / 'scripts' / 'replay'), '--bag', str(bag), '--out', str(out),
         '--nodes', 'speech_localization', '--params-file', str(CONFIG), '--rate', '1',
         '--settle', '2'], capture_output=True, text=True, timeout=300,
        # a private localhost domain: no other ROS graph on the machine mixes in
        env=dict(os.environ, **private_domain()))
    if result.returncode:
        raise RuntimeError(result.stdout + result.stderr)
    directions, azimuths, diagnostics = [], [], {}
    with AnyReader([out], default_typestore=typestore()) as reader:
        for connection, _, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            if connection.topic == speech_topics.DIRECTION:
                directions.append(stamp_ns(message.header.stamp))
            elif connection.topic == speech_topics.AZIMUTH:
                azimuths.append(message.data)
            elif connection.topic == '/diagnostics':
                diagnostics = {v.key: v.value for v in message.status[0].values}
    return list(zip(directions, azimuths)), diagnostics


def driver_stamps(directions: int, seed: int) -> dict:
    """The node on the same audio stamped exactly and as naoqi_driver stamps it."""
    audio = audio_scene.speech_around(directions, rt60_s=0.4)
    runs = {}
    with tempfile.TemporaryDirectory() as temporary:
        for stamping in ('exact', 'naoqi'):
            bag = write_bag(BagScenario(f'around_{stamping}', audio=audio,
                                        audio_stamping=stamping), Path(temporary), seed)
            runs[stamping] = replayed_estimates(bag, Path(temporary) / f'out_{stamping}')
    (exact, exact_diagnostics), (naoqi, naoqi_diagnostics) = runs['exact'], runs['naoqi']
    errors_ms = [abs(a - b) / 1e6 for (a, _), (b, _) in zip(naoqi, exact)]
    return {'set': f'speech_around {directions} directions, RT60 0.4 s, node via scripts/replay',
            'estimates_exact_stamps': len(exact), 'estimates_naoqi_stamps': len(naoqi),
            'same_azimuths': [a for _, a in naoqi] == [a for _, a in exact],
            'stamp_error_ms': {'p50': round(float(np.median(errors_ms)), 2),
                               'max': round(float(max(errors_ms)), 2)} if errors_ms else None,
            'discontinuities_exact': int(exact_diagnostics.get('audio discontinuities', -1)),
            'discontinuities_naoqi': int(naoqi_diagnostics.get('audio discontinuities', -1))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--directions', type=int, default=12)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--freq-range', type=int, nargs=2, metavar=('MIN', 'MAX'),
                        help="the node's band to try instead of the configured one (Hz)")
    parser.add_argument('--no-replay', action='store_true',
                        help='skip the node runs with exact and naoqi-like stamps')
    parser.add_argument('--real-seeds', type=int, default=2,
                        help='draws of the real-speech scenario per fan model')
    args = parser.parse_args()
    config = node_config()
    if args.freq_range:
        config['freq_range_min'], config['freq_range_max'] = args.freq_range
    n_chunks = config['num_chunks_for_localization']
    array = load_microphone_array(audio_scene.GEOMETRY_PATH)
    rows = [list(audio_scene.MICROPHONES).index(name) for name in array.names]
    estimators = {
        'node': NodeEstimator(array.positions, config),
        'pra_default': PyroomacousticsEstimator(array.positions, config, node_settings=False),
        'pra_node_settings': PyroomacousticsEstimator(array.positions, config,
                                                      node_settings=True),
    }
    report = {'benchmark': 'localization', 'directions': args.directions,
              'window_s': round(n_chunks * audio_scene.CHUNK_SAMPLES / audio_scene.FS, 3),
              'node_settings': {k: config[k] for k in (
                  'angular_resolution', 'freq_range_min', 'freq_range_max', 'nfft',
                  'confidence_threshold')},
              # the machine's load while it ran: timings on a shared machine vary
              'machine': {'cpus': os.cpu_count(), 'load_1min': round(os.getloadavg()[0], 2)}}
    timings = {name: [] for name in estimators}
    for room, rt60_s in (('anechoic', None), ('reverberant', 0.4)):
        audio, truth = audio_scene.synthesize(
            audio_scene.speech_around(args.directions, rt60_s=rt60_s), seed=args.seed)
        windows = list(speech_windows(audio[rows], truth, n_chunks))
        for name, estimator in estimators.items():
            threshold = config['confidence_threshold'] if name == 'node' else None
            result, seconds = evaluate(estimator, windows, threshold)
            report.setdefault(name, {})[room] = result
            timings[name] += seconds
    for name, seconds in timings.items():
        report[name]['ms_per_estimate'] = round(1e3 * float(np.median(seconds)), 2)
    noise, _ = audio_scene.synthesize(audio_scene.noise_only(20.0), seed=args.seed)
    node = estimators['node']
    confidences = [node(window)[1] for window in all_windows(noise[rows], n_chunks)]
    report['node']['noise_only_published_share'] = round(
        float(np.mean(np.array(confidences) >= config['confidence_threshold'])), 4)
    if (audio_scene.SPEECH_DEV / 'transcripts.tsv').is_file():
        report['robot_noise_real_speech'] = robot_noise(config, array.positions, rows,
                                                        args.real_seeds)
    else:
        report['robot_noise_real_speech'] = f'skipped: no clips at {audio_scene.SPEECH_DEV}'
    if not args.no_replay:
        report['driver_stamps'] = driver_stamps(args.directions, args.seed)
    print(json.dumps(report))


if __name__ == '__main__':
    main()
