"""Speech recognition latency, accuracy and cost: the node against faster-whisper's own VAD
on generated speech, and against the same model on perfectly cut real speech.

    scripts/bench asr [--seeds 2] [--real-seeds 3] [--channel ID] [--noise-cleaning]
                      [--beamformer channel|delay_and_sum] [--end-turn-on-sentence B]
                      [--context-window-s S] [--utterance-pause-ms MS]
                      [--onset-lookback-ms MS] [--pre-speech-buffer-ms MS] [--noise-s 20]
                      [--fan-model copies|in_head|mixed] [--log-dir DIR]

Two sets, sent as naoqi AudioBuffers in real time, stamped as naoqi_driver does (arrival
time with jitter and late bursts, dec_bags.audio_stamps), to the speech_recognition node,
run as a process in continuous mode with its packaged configuration:

  - generated (dec_bags.audio_scene.asr_utterances: 12 espeak-ng requests of 1.5-4.5 s,
    2 s apart, Pepper's recorded fan noise at 10 dB SNR, one recording per seed);
  - real (audio_scene.real_speech: the 7 real clips of ../shared/data/speech_dev by four
    speakers, one turn of two clips said with a 0.3 s pause, from all around the robot, room
    RT60 0.3 s, fan noise at 15 dB SNR, one recording per `--real-seeds` seed); skipped
    with a note when the clips are absent.

For each sentence:

  - latency: from the true end of the sentence (ground truth) to the arrival of its
    transcript on /speech_event/text here; it includes the silence the node must hear
    before it may end the utterance (min_silence_duration_ms), the VAD's lag, the 85 ms
    audio messages and whatever Whisper still had to do;
  - WER: all references joined against all transcripts joined, in order.

Then fan noise alone (`--noise-s` seconds, sent 4x faster) must give no transcript. The
node's /diagnostics give the VAD cost per chunk and Whisper's real-time factor.

Baselines, in the same run, on the same recordings (resampled whole):
  - generated set: faster-whisper's `transcribe(vad_filter=True)` (its own Silero VAD with
    its defaults) on each whole recording of the node's `channel` microphone, as an offline
    recogniser would do it: its latency is the time from each sentence's end to the end of
    the recording plus the processing;
  - real set: the node's Whisper model on each clip cut at its true start and end (oracle
    cuts, no context), on the `channel` microphone and on the array through the node's MVDR
    against the 0.8 s of noise before the clip: what the node's segmentation can at best
    give that model on what it hears.

Prints one JSON line. Timings come from this 2-core machine, shared with other work.
"""

import argparse
import json
import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from naoqi_bridge_msgs.msg import AudioBuffer
from rclpy.qos import QoSProfile, ReliabilityPolicy
from scipy.signal import resample_poly
from std_msgs.msg import String

from dec_bags import audio_scene
from dec_bags.audio_stamps import arrival_stamps
from dec_bags.dds_isolation import isolate_dds
from dec_bags.processes import default_params_file, start_node, stop_node
from dec_bags.replay import wait_until_ready
from dec_bags.ros_io import spun_node
from dec_bags.word_error_rate import word_error_rate
from dec_common.core.percentile import percentile
from launch_all.core.nodes import NODES
from speech_event import topics as speech_topics
from speech_event.core.beamformer import ArrayBeamformer, ArrayRecorder, Mvdr
from speech_event.core.noise_covariance import NoiseLearner
from speech_event.core.segment_transcriber import WhisperTranscriber
from speech_event.core.silero_vad import CHUNK_SAMPLES, SAMPLE_RATE

SPEC = NODES['speech_recognition']
MESSAGE_S = audio_scene.CHUNK_SAMPLES / audio_scene.FS
MODELS_DIR = audio_scene.WORKSPACE / 'speech_event' / 'models'


class NodeUnderTest:
    """The node as a process, fed and listened to from here."""

    def __init__(self, ros, noise_cleaning: bool, overrides: dict, log_dir: Path):
        self.ros = ros
        self.texts = []                       # (arrival time, text)
        self.diagnostics = None
        self.ros.create_subscription(String, speech_topics.TEXT, self._on_text, 100)
        self.ros.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 10)
        self._publisher = self.ros.create_publisher(
            AudioBuffer, speech_topics.MICROPHONE,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        parameters = dict(overrides, action_server=False, noise_cleaning_enabled=noise_cleaning)
        overrides_file = log_dir / 'benchmark.yaml'
        overrides_file.write_text(yaml.safe_dump(
            {'speech_recognition': {'ros__parameters': parameters}}))
        self.process = start_node(SPEC, [default_params_file(SPEC), overrides_file], log_dir)
        wait_until_ready(self.ros, [self.process], 60)
        deadline = time.monotonic() + 30
        while self._publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        self._start_ns = 1_700_000_000 * 10**9
        self._recordings = 0

    def _on_text(self, msg):
        self.texts.append((time.monotonic(), msg.data))

    def _on_diagnostics(self, msg):
        for status in msg.status:
            if status.name.startswith('speech_recognition'):
                self.diagnostics = {v.key: v.value for v in status.values}

    def play(self, audio: np.ndarray, speed: float = 1.0) -> float:
        """Send `audio` as the driver would, each message when it arrives there and stamped
        then (naoqi-like stamps); return the time its first sample was 'recorded'."""
        chunks = audio_scene.naoqi_chunks(audio)
        self._recordings += 1
        stamps = arrival_stamps(len(chunks), MESSAGE_S, self._start_ns, 'naoqi',
                                seed=self._recordings)
        started = time.monotonic()
        for stamp_ns, payload in zip(stamps, chunks):
            time.sleep(max(0.0, started + (stamp_ns - self._start_ns) / 1e9 / speed
                           - time.monotonic()))
            message = AudioBuffer(frequency=audio_scene.FS, channel_map=audio_scene.CHANNEL_MAP)
            message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 10**9)
            message.data = payload.tolist()
            self._publisher.publish(message)
        # the next recording goes on the same stream, as the driver's would
        self._start_ns += round(len(chunks) * MESSAGE_S * 1e9)
        return started

    def wait_quiet(self, seconds: float) -> None:
        """Until no transcript has come for `seconds`."""
        last = len(self.texts)
        quiet_since = time.monotonic()
        while time.monotonic() - quiet_since < seconds:
            time.sleep(0.1)
            if len(self.texts) != last:
                last, quiet_since = len(self.texts), time.monotonic()

    def close(self) -> int:
        return stop_node(self.process)


def assign(texts, started: float, segments):
    """Transcripts to sentences: each to the last sentence that had ended when it came."""
    hypotheses = [[] for _ in segments]
    latencies = [None] * len(segments)
    for arrived, text in texts:
        ended = [k for k, s in enumerate(segments) if started + s['end_s'] <= arrived]
        if not ended:
            continue
        k = ended[-1]
        hypotheses[k].append(text)
        if latencies[k] is None:
            latencies[k] = arrived - (started + segments[k]['end_s'])
    return [' '.join(h) for h in hypotheses], latencies


def whisper_model(model_name: str):
    from faster_whisper import WhisperModel
    return WhisperModel(str(MODELS_DIR / model_name), device='cpu', compute_type='int8',
                        cpu_threads=os.cpu_count() or 0, local_files_only=True)


def microphone_row(channel: int) -> int:
    """The row of audio_scene's [4, n] signals holding AudioBuffer channel id `channel`."""
    names = list(audio_scene.MICROPHONES)
    return next(k for k, name in enumerate(names) if audio_scene.NAOQI_CHANNEL[name] == channel)


def as_heard(audio: np.ndarray, row: int) -> np.ndarray:
    """Microphone `row` as the node hears it: int16 in the AudioBuffer, then 16 kHz (tiny.en's
    text changes with such small differences)."""
    pcm = np.clip(np.rint(audio[row] * 32767.0), -32768, 32767) / 32768.0
    return resample_poly(pcm, 1, 3).astype(np.float32)


def baseline(model, recordings, row: int):
    """faster-whisper's own pipeline on each whole recording."""
    hypotheses, latencies, processing = [], [], []
    for audio, truth in recordings:
        mono = as_heard(audio, row)
        started = time.perf_counter()
        segments, _ = model.transcribe(mono, language='en', vad_filter=True)
        hypotheses.append(' '.join(s.text.strip() for s in segments))
        seconds = time.perf_counter() - started
        processing.append(seconds)
        latencies += [truth['duration_s'] - s['end_s'] + seconds for s in truth['segments']]
    return hypotheses, latencies, processing


def configured(name: str, override):
    """The node's parameter `name`: the override, else its packaged configuration's."""
    if override is not None:
        return override
    packaged = yaml.safe_load(Path(default_params_file(SPEC)).read_text())
    return packaged['speech_recognition']['ros__parameters'][name]


def percentiles(values):
    values = [v for v in values if v is not None]
    return {'p50': round(percentile(values, 0.5), 3),
            'p95': round(percentile(values, 0.95), 3)} if values else None


def oracle_cuts(transcribe, recordings, row: int, beamformed: bool = False):
    """The node's Whisper call on each sentence cut at its true start and end, heard on
    microphone `row` or (beamformed) through the node's MVDR against the 0.8 s of noise
    before the sentence (its pre-speech buffer)."""
    mvdr = Mvdr(audio_scene.microphone_positions(), SAMPLE_RATE)
    lead_in = round(0.8 * SAMPLE_RATE)
    hypotheses = []
    for audio, truth in recordings:
        heard = np.stack([as_heard(audio, k) for k in range(len(audio))])
        for s in truth['segments']:
            start, end = round(s['start_s'] * SAMPLE_RATE), round(s['end_s'] * SAMPLE_RATE)
            if beamformed:
                noise = min(lead_in, start)
                hypotheses.append(transcribe(mvdr(heard[:, start - noise:end],
                                                  noise).audio[noise:]))
            else:
                hypotheses.append(transcribe(heard[row, start:end]))
    return hypotheses


def front_end_cost(recordings) -> float:
    """The array front end's share of one core, as the node runs it beside the VAD: every
    buffer's four microphones resampled and kept, the noise learned from the chunks the VAD
    calls noise (here: those outside the true sentences), MVDR on each sentence with its
    0.8 s lead-in."""
    beamformer = ArrayBeamformer(audio_scene.microphone_positions(), SAMPLE_RATE, mvdr=True)
    seconds, audio_s = 0.0, 0.0
    for audio, truth in recordings:
        recorder = ArrayRecorder(4, audio_scene.FS, SAMPLE_RATE, truth['duration_s'] + 1)
        learner = NoiseLearner(beamformer.noise, recorder.span, SAMPLE_RATE // 2,
                               SAMPLE_RATE // 2)
        speech = [(round(s['start_s'] * SAMPLE_RATE), round(s['end_s'] * SAMPLE_RATE))
                  for s in truth['segments']]
        position = 0
        started = time.perf_counter()
        pcm = np.clip(np.rint(audio * 32767.0), -32768, 32767) / 32768.0
        for first in range(0, pcm.shape[1], audio_scene.CHUNK_SAMPLES):
            recorder.push(pcm[:, first:first + audio_scene.CHUNK_SAMPLES])
            while position + CHUNK_SAMPLES <= recorder.end:
                end = position + CHUNK_SAMPLES
                learner.chunk(position, end, not any(a < end and position < b
                                                     for a, b in speech))
                position = end
        for a, b in speech:
            lead_in = min(a, round(0.8 * SAMPLE_RATE))
            beamformer(recorder.span(a - lead_in, b), lead_in)
        seconds += time.perf_counter() - started
        audio_s += truth['duration_s']
    return round(seconds / audio_s, 4)


def run_set(node: NodeUnderTest, recordings):
    """Play each recording to the node: its transcripts per sentence and their latencies."""
    hypotheses, latencies = [], []
    for audio, truth in recordings:
        started = node.play(audio)
        node.wait_quiet(3.0)
        texts, node.texts = node.texts, []
        said, waited = assign(texts, started, truth['segments'])
        hypotheses += said
        latencies += waited
    return hypotheses, latencies


def cpu_model() -> str:
    for line in Path('/proc/cpuinfo').read_text().splitlines():
        if line.startswith('model name'):
            return line.split(':', 1)[1].strip()
    return 'unknown'


def wer(references, hypotheses) -> float:
    return round(word_error_rate([' '.join(references)], [' '.join(hypotheses)]), 3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', type=int, default=2,
                        help='recordings of the generated set (noise draws)')
    parser.add_argument('--real-seeds', type=int, default=3,
                        help='recordings of the real-speech set (noise draws); 0 skips it')
    parser.add_argument('--channel', type=int,
                        help="the node's channel (AudioBuffer id; default: its configuration's)")
    parser.add_argument('--noise-cleaning', action='store_true', help='run the denoiser')
    parser.add_argument('--beamformer', choices=('channel', 'delay_and_sum'),
                        help="the node's beamformer (default: its configuration's)")
    parser.add_argument('--end-turn-on-sentence', choices=('true', 'false'),
                        help="the node's end_turn_on_sentence (default: its configuration's)")
    parser.add_argument('--context-window-s', type=float,
                        help='the node\'s context_window_s (default: its configuration\'s)')
    parser.add_argument('--utterance-pause-ms', type=int,
                        help='the node\'s utterance_pause_ms (default: its configuration\'s)')
    parser.add_argument('--onset-lookback-ms', type=int,
                        help='the node\'s onset_lookback_ms (default: its configuration\'s; '
                             '0: the lead-in before 2026-12-16)')
    parser.add_argument('--pre-speech-buffer-ms', type=int,
                        help='the node\'s pre_speech_buffer_ms (default: its configuration\'s; '
                             '200: the spec\'s and the value before 2026-12-18)')
    parser.add_argument('--whisper-model-id',
                        help='a model in speech_event/models/ (default: the configuration\'s); '
                             'the baselines use the same one')
    parser.add_argument('--noise-s', type=float, default=20.0, help='seconds of noise alone')
    parser.add_argument('--fan-model', choices=audio_scene.FAN_MODELS, default='copies',
                        help="how Pepper's fan reaches the microphones in both sets")
    parser.add_argument('--log-dir', type=Path, help='keep the node log here')
    args = parser.parse_args()
    isolate_dds()
    generated = replace(audio_scene.asr_utterances(), fan_model=args.fan_model)
    recordings = [audio_scene.synthesize(generated, seed) for seed in range(args.seeds)]
    real_available = (audio_scene.SPEECH_DEV / 'transcripts.tsv').is_file()
    real_scene = replace(audio_scene.real_speech(), fan_model=args.fan_model)
    real = [audio_scene.synthesize(real_scene, seed)
            for seed in range(args.real_seeds)] if real_available else []
    references = [s['text'] for _, truth in recordings for s in truth['segments']]
    real_references = [s['text'] for _, truth in real for s in truth['segments']]
    load = round(os.getloadavg()[0], 2)
    with tempfile.TemporaryDirectory() as temporary, spun_node('asr_benchmark') as ros:
        log_dir = args.log_dir or Path(temporary)
        log_dir.mkdir(parents=True, exist_ok=True)
        overrides = {name: value for name, value in (
            ('context_window_s', args.context_window_s),
            ('utterance_pause_ms', args.utterance_pause_ms),
            ('onset_lookback_ms', args.onset_lookback_ms),
            ('pre_speech_buffer_ms', args.pre_speech_buffer_ms),
            ('channel', args.channel),
            ('beamformer', args.beamformer),
            ('end_turn_on_sentence', None if args.end_turn_on_sentence is None
             else args.end_turn_on_sentence == 'true'),
            ('whisper_model_id', args.whisper_model_id)) if value is not None}
        node = NodeUnderTest(ros, args.noise_cleaning, overrides, log_dir)
        try:
            hypotheses, latencies = run_set(node, recordings)
            real_hypotheses, real_latencies = run_set(node, real)
            noise, _ = audio_scene.synthesize(
            replace(audio_scene.noise_only(args.noise_s), fan_model=args.fan_model), seed=99)
            node.play(noise, speed=4.0)
            node.wait_quiet(3.0)
            noise_transcripts = [text for _, text in node.texts]
            time.sleep(1.5)       # one more diagnostics period, with the last counts
            diagnostics = node.diagnostics or {}
        finally:
            exit_code = node.close()
    model_name = configured('whisper_model_id', args.whisper_model_id)
    channel = configured('channel', args.channel)
    row = microphone_row(channel)
    base_hypotheses, base_latencies, base_processing = baseline(
        whisper_model(model_name), recordings, row)
    whisper = WhisperTranscriber(str(MODELS_DIR / model_name), 'cpu', 'int8', 'en',
                                 local_files_only=True)
    oracle = oracle_cuts(whisper, real, row)
    oracle_beamformed = oracle_cuts(whisper, real, row, beamformed=True)
    audio_s = sum(truth['duration_s'] for _, truth in recordings)
    microphone = list(audio_scene.MICROPHONES)[row].lower().replace('_', '-')
    report = {
        'benchmark': 'asr',
        'set': f'{len(references)} sentences (asr_utterances x {args.seeds} seeds), fan noise '
               f'10 dB SNR ({args.fan_model}), {microphone} microphone (channel {channel}), '
               'naoqi-like stamps',
        'node': {
            'model': f'{model_name} cpu int8',
            'beamformer': configured('beamformer', args.beamformer),
            'end_turn_on_sentence': configured('end_turn_on_sentence',
                                               None if args.end_turn_on_sentence is None
                                               else args.end_turn_on_sentence == 'true'),
            'noise_cleaning': args.noise_cleaning,
            'context_window_s': configured('context_window_s', args.context_window_s),
            'utterance_pause_ms': configured('utterance_pause_ms', args.utterance_pause_ms),
            'onset_lookback_ms': configured('onset_lookback_ms', args.onset_lookback_ms),
            'pre_speech_buffer_ms': configured('pre_speech_buffer_ms',
                                               args.pre_speech_buffer_ms),
            'latency_s': percentiles(latencies),
            'missed_sentences': sum(1 for h in hypotheses if not h),
            'wer': wer(references, hypotheses),
            'vad_ms_per_chunk': float(diagnostics.get('vad ms per chunk', 'nan')),
            'real_time_factor': float(diagnostics.get('transcription real-time factor', 'nan')),
            'early_results_used': int(diagnostics.get('early results used', -1)),
            'segments_transcribed': int(diagnostics.get('segments transcribed', -1)),
            'gaps': int(diagnostics.get('gaps', -1)),
            'noise_only_s': args.noise_s,
            'noise_only_transcripts': len(noise_transcripts),
            'array_front_end_core_share': front_end_cost(recordings),
            'exit_code': exit_code,
        },
        'baseline_faster_whisper_vad_filter': {
            'latency_s': percentiles(base_latencies),
            'wer': wer(references, base_hypotheses),
            'real_time_factor': round(sum(base_processing) / audio_s, 3),
        },
        'real_speech': {
            'set': f'{len(real_references)} real clips (real_speech x {args.real_seeds} seeds), '
                   f'RT60 0.3 s, fan noise 15 dB SNR ({args.fan_model}), naoqi-like stamps',
            'node_wer': wer(real_references, real_hypotheses),
            'oracle_cut_wer': wer(real_references, oracle),
            'oracle_cut_wer_mvdr': wer(real_references, oracle_beamformed),
            'node_latency_s': percentiles(real_latencies),
            'transcripts': [h for h in real_hypotheses if h],
        } if real else ('skipped: --real-seeds 0' if real_available else
                        f'skipped: no clips at {audio_scene.SPEECH_DEV}'),
        'machine': {'cpus': os.cpu_count(), 'cpu': cpu_model(), 'load_1min': load,
                    'whisper_kernel': os.environ.get('CT2_FORCE_CPU_ISA', 'default'),
                    'shared': True},
    }
    print(json.dumps(report))


if __name__ == '__main__':
    main()
