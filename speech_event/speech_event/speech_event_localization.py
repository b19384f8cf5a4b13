"""The speech_localization node: the azimuth of a sound source from Pepper's microphones.

A thin ROS shell around srp_phat.Localizer. Audio is received on the executor thread and
accumulated, one microphone scored by the speech gate's VAD as it comes (robot_noise_doa);
every 1 / update_rate_hz seconds of audio the last num_chunks_for_localization x 4096 samples
(counted in samples, whatever the driver's buffer size) go to the localizer on a worker thread (dec_common.core.latest_worker), so a slow estimate
never holds up the reception of audio: a window with speech is located (against the robot's
noise, learned from the windows without), one without is not. Outputs carry the time of the
centre of the analysed window (when the sound was: stream_clock turns the driver's arrival
stamps into sample times) and the microphones' frame. Beyond the spec's five outputs, each
estimate is also published stamped with its confidence (/speech_localization/estimate),
which the unstamped azimuth and confidence topics cannot pair reliably.
"""

import math
import threading
import time
from collections import deque
from dataclasses import replace

from geometry_msgs.msg import PoseStamped, Quaternion, Vector3Stamped
from naoqi_bridge_msgs.msg import AudioBuffer
from rclpy.duration import Duration
from rclpy.time import Time
from std_msgs.msg import Float32, Header
from visualization_msgs.msg import Marker

from dec_common.core.latest_worker import LatestWorker
from dec_common.core.problem_log import ProblemLog
from dec_common.core.stamps import stamp_ns
from dec_common.core.startup_error import StartupError
from dec_common.diagnostics import OK, WARN
from dec_common.managed_node import ManagedNode
from dec_interfaces.msg import SoundDirection
from speech_event import topics
from speech_event.audio_qos import audio_subscription_qos
from speech_event.core import speech_recognition_setup as setup
from speech_event.core.audio_input import (SPEC_CHUNK_SAMPLES, AudioChunk, AudioFormatError,
                                           AudioWindow, WindowScheduler, decode_buffer)
from speech_event.core.microphone_array import GeometryError, load_pepper_microphone_array
from speech_event.core.noise_covariance import NoiseCovariance
from speech_event.core.robot_noise_doa import MIN_SPEECH_CHUNKS, SpeechGate, WhitenedSrp
from speech_event.core.srp_phat import (Localizer, LocalizationResult, SettingsError, SrpPhat,
                                   SrpPhatSettings)
from speech_event.core.stream_clock import StreamClock
from speech_event.speech_event_parameters import SPEECH_LOCALIZATION_PARAMETERS

# The array cannot measure range: source_pose and the marker put the source this far away.
NOMINAL_SOURCE_DISTANCE_M = 1.0
WARNING_THROTTLE_S = 5.0
# Estimate windows of audio the subscription queues while the executor is busy.
AUDIO_QUEUE_WINDOWS = 2
_COUNTS = ('messages', 'bad_buffers', 'gaps', 'accepted', 'low_confidence', 'quiet',
           'no_speech', 'failed')


class SpeechLocalizationNode(ManagedNode):

    def __init__(self, **kwargs):
        super().__init__('speech_localization', **kwargs)

    def configure(self) -> None:
        self.config = config = self.read_parameters(SPEECH_LOCALIZATION_PARAMETERS,
                                                    self._apply_parameters)
        try:
            self._array = load_pepper_microphone_array()
            srp = SrpPhat(self._array.positions, SrpPhatSettings(
                config.sample_rate, config.nfft, config.angular_resolution,
                config.freq_range_min, config.freq_range_max, config.speed_of_sound))
        except (GeometryError, SettingsError) as error:
            raise StartupError(str(error)) from None
        if config.channel not in self._array.channels:
            raise StartupError(
                f"parameter 'channel' = {config.channel} is not one of the array's microphones "
                f'{list(self._array.channels)} (data/pepper_microphones.yaml)')
        self._gate_row = list(self._array.channels).index(config.channel)
        self._gate = SpeechGate(setup.load_vad(), config.sample_rate,
                                config.speech_gate_threshold) \
            if config.speech_gate_threshold > 0 else None
        whitened = None
        if config.noise_whitening:
            noise = NoiseCovariance(len(self._array.channels), config.nfft, config.sample_rate,
                                    config.array_noise_time_constant_s)
            if config.array_noise_recording:
                setup.seed_noise(noise, config.array_noise_recording)
            whitened = WhitenedSrp(srp, self._array.positions, noise)
        self._whitened = whitened
        self._localizer = Localizer(srp, config.intensity_threshold,
                                    config.confidence_threshold,
                                    config.smoothing_window if config.enable_smoothing else None,
                                    whitened)
        self._problems = ProblemLog(self.get_logger(), WARNING_THROTTLE_S)
        self.counts = dict.fromkeys(_COUNTS, 0)
        self._counts_at_last_report = dict(self.counts)
        self._last_bad_buffer = ''
        self._compute_s = deque(maxlen=1000)    # SRP-PHAT time per estimate, this period
        self._compute_lock = threading.Lock()
        self.diagnostics.hardware_id = 'pepper_head_microphones'

    def activate(self) -> None:
        config = self.config
        # a new stream: what came before the deactivation is not continued
        self._scheduler = WindowScheduler(self._window_samples(), 1.0 / config.update_rate_hz)
        self._stream_clock = StreamClock(config.sample_rate)
        if self._gate is not None:
            self._gate.reset()
        self._outputs = {
            name: self.create_active_publisher(message_type, topic, 10)
            for name, message_type, topic in (
                ('azimuth', Float32, topics.AZIMUTH),
                ('direction', Vector3Stamped, topics.DIRECTION),
                ('confidence', Float32, topics.CONFIDENCE),
                ('source_pose', PoseStamped, topics.SOURCE_POSE),
                ('visualization', Marker, topics.VISUALIZATION),
                ('estimate', SoundDirection, topics.ESTIMATE))}
        # The newest window waits for the localizer; a newer one replaces it while the
        # localizer is busy (counted as dropped), keeping the break of a window it replaces.
        self._worker = LatestWorker(self._localize, self._report_failure,
                                    name='speech-localization', combine=_keep_break)
        self.release_on_deactivate(self._worker.stop)
        # Last, so that the node is ready once it subscribes (replay waits for this).
        self.create_watched_subscription(
            AudioBuffer, config.microphone_topic, self._on_audio,
            audio_subscription_qos(AUDIO_QUEUE_WINDOWS * config.num_chunks_for_localization),
            'audio', 'microphone_topic')
        self.log_ready(
            f'listening on '
            f'{self.resolve_topic_name(config.microphone_topic)}: microphones '
            f'{", ".join(self._array.names)} in frame {self._array.frame_id}; SRP-PHAT over '
            f'{config.angular_resolution} azimuths, {config.freq_range_min}-'
            f'{config.freq_range_max} Hz, {self._window_samples()} samples '
            f'({self._window_samples() / config.sample_rate:.2f} s) per estimate at '
            f'{config.update_rate_hz:g} Hz; speech gate '
            + (f'on channel {config.channel} at {config.speech_gate_threshold:g}'
               if self._gate is not None else 'off')
            + '; noise whitening ' + ('on' if self._whitened is not None else 'off'))

    def _window_samples(self) -> int:
        return self.config.num_chunks_for_localization * SPEC_CHUNK_SAMPLES

    def _apply_parameters(self, config, _changes) -> None:
        self._localizer.intensity_threshold = config.intensity_threshold
        self._localizer.confidence_threshold = config.confidence_threshold

    # -- receiving audio (executor thread) -----------------------------------------------

    def _on_audio(self, message: AudioBuffer) -> None:
        self.counts['messages'] += 1
        try:
            samples = decode_buffer(message.data, message.channel_map, message.frequency,
                                    self._array.channels, self.config.sample_rate)
        except AudioFormatError as error:
            self.counts['bad_buffers'] += 1
            self._last_bad_buffer = str(error)
            self._problems.warn(str(error))
            return
        reading = self._stream_clock.observe(stamp_ns(message.header.stamp), samples.shape[1])
        if reading.gap:
            gap = reading.gap
            self.counts['gaps'] += 1
            self._scheduler.restart_after_gap(gap.retimed_buffers, round(gap.missing_s * 1e9))
            if self._gate is not None:
                self._gate.reset()
            self._problems.warn(
                f'audio discontinuity of {gap.missing_s * 1e3:+.0f} ms, '
                f'{gap.retimed_buffers + 1} buffer(s) ago (messages lost, or a driver stall); '
                'accumulation restarted after it')
        heard = self._gate.push(samples[self._gate_row]) if self._gate is not None else 0
        window = self._scheduler.add(AudioChunk(samples, self.config.sample_rate,
                                                reading.start_ns, heard))
        if window is None:
            return
        if self._gate is not None:
            window = replace(window, speech=window.speech_chunks >= MIN_SPEECH_CHUNKS)
        if window.samples.shape[1] < self.config.nfft:
            self._problems.warn(
                f'{window.samples.shape[1]} samples per estimate is fewer than nfft '
                f'{self.config.nfft}; raise num_chunks_for_localization')
            return
        self._worker.submit(window)

    # -- localizing (worker thread) ------------------------------------------------------

    def _localize(self, window: AudioWindow) -> None:
        started = time.perf_counter()
        result = self._localizer.process(window.samples, window.continues_previous,
                                         window.speech)
        if result.verdict not in ('quiet', 'no_speech'):   # windows that were located
            with self._compute_lock:
                self._compute_s.append(time.perf_counter() - started)
        self.counts[result.verdict] += 1
        if result.verdict == 'accepted':
            self._publish(result, window)

    def _report_failure(self, error: Exception) -> None:
        self.counts['failed'] += 1
        self._problems.failure(error, 'localizing a window')

    def _publish(self, result: LocalizationResult, window: AudioWindow) -> None:
        header = Header(stamp=Time(nanoseconds=window.centre_ns).to_msg(),
                        frame_id=self._array.frame_id)
        azimuth = math.radians(result.azimuth_deg)
        unit = (math.cos(azimuth), math.sin(azimuth), 0.0)
        centre = self._array.centre
        yaw = Quaternion(z=math.sin(azimuth / 2), w=math.cos(azimuth / 2))

        direction = Vector3Stamped(header=header)
        direction.vector.x, direction.vector.y, direction.vector.z = unit
        pose = PoseStamped(header=header)
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (
            float(c + NOMINAL_SOURCE_DISTANCE_M * u) for c, u in zip(centre, unit))
        pose.pose.orientation = yaw
        marker = Marker(header=header, ns='speech_localization', id=0, type=Marker.ARROW,
                        action=Marker.ADD,
                        lifetime=Duration(seconds=2.0 / self.config.update_rate_hz).to_msg())
        marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = (
            float(c) for c in centre)
        marker.pose.orientation = yaw
        marker.scale.x, marker.scale.y, marker.scale.z = NOMINAL_SOURCE_DISTANCE_M, 0.04, 0.04
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.1, 0.8, 0.2, 0.9

        self._outputs['azimuth'].publish(Float32(data=result.azimuth_deg))
        self._outputs['direction'].publish(direction)
        self._outputs['confidence'].publish(Float32(data=result.estimate.confidence))
        self._outputs['source_pose'].publish(pose)
        self._outputs['visualization'].publish(marker)
        self._outputs['estimate'].publish(SoundDirection(
            header=header, azimuth=result.azimuth_deg, confidence=result.estimate.confidence))

    # -- diagnostics (executor thread) ---------------------------------------------------

    def health(self):
        counts = dict(self.counts, dropped=self._worker.dropped)
        period = {name: counts[name] - self._counts_at_last_report.get(name, 0)
                  for name in counts}
        self._counts_at_last_report = counts
        with self._compute_lock:
            compute_ms = [1e3 * s for s in self._compute_s]
            self._compute_s.clear()
        problems = []
        if not period['messages']:
            problems.append(f'no audio on {self.resolve_topic_name(self.config.microphone_topic)}')
        if period['bad_buffers']:
            problems.append(f'bad audio buffers: {self._last_bad_buffer}')
        if period['gaps']:
            problems.append('audio discontinuities')
        if period['failed']:
            problems.append('localizing failed (traceback in the log)')
        if period['dropped']:
            problems.append('localizer too slow for update_rate_hz; windows dropped')
        none = 'none this period'
        values = {
            'audio messages per second': period['messages'] / self.DIAGNOSTICS_PERIOD_S,
            'bad buffers': counts['bad_buffers'],
            'last bad buffer': self._last_bad_buffer or 'none',
            'audio discontinuities': counts['gaps'],
            'estimates published': counts['accepted'],
            'estimates discarded (low confidence)': counts['low_confidence'],
            'windows below intensity_threshold': counts['quiet'],
            'windows without speech (speech gate)': counts['no_speech'],
            'robot noise learned (s)': round(self._whitened.noise.noise_s, 1)
            if self._whitened is not None else 'noise_whitening off',
            'windows dropped (localizer busy)': counts['dropped'],
            'windows failed': counts['failed'],
            'compute time per estimate mean (ms)':
                sum(compute_ms) / len(compute_ms) if compute_ms else none,
            'compute time per estimate max (ms)': max(compute_ms, default=none),
        }
        return (WARN if problems else OK), '; '.join(problems) or 'localizing', values


def _keep_break(waiting: AudioWindow, newer: AudioWindow) -> AudioWindow:
    """The window that replaces a waiting one: a break before the waiting one (a gap, a
    restart) must still reach the smoothing."""
    return newer if waiting.continues_previous else replace(newer, continues_previous=False)
