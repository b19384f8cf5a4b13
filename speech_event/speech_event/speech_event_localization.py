"""The speech_localization node: the azimuth of a sound source from Pepper's microphones.

A thin ROS shell around srp_phat.Localizer. Audio is received in the default callback group
and accumulated; every 1 / update_rate_hz seconds of audio the last
num_chunks_for_localization messages go to SRP-PHAT in a callback group of their own, so a
slow estimate never holds up the reception of audio. Outputs carry the time of the centre
of the analysed window (when the sound was: stream_clock turns the driver's arrival stamps
into sample times) and the microphones' frame.
"""

import math
import threading
import time
from dataclasses import replace
from typing import Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Quaternion, Vector3Stamped
from naoqi_bridge_msgs.msg import AudioBuffer
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.time import Time
from std_msgs.msg import Float32, Header
from visualization_msgs.msg import Marker

from dec_common.node_runner import StartupError
from dec_common.parameters import declare_parameters, watch_live_parameters
from speech_event.audio_input import (AudioChunk, AudioFormatError, AudioWindow,
                                      WindowScheduler, decode_buffer)
from speech_event.audio_qos import audio_subscription_qos
from speech_event.microphone_array import GeometryError, load_pepper_microphone_array
from speech_event.speech_event_parameters import SPEECH_LOCALIZATION_PARAMETERS
from speech_event.srp_phat import (Localizer, LocalizationResult, SettingsError, SrpPhat,
                                   SrpPhatSettings)
from speech_event.stream_clock import StreamClock

# The array cannot measure range: source_pose and the marker put the source this far away.
NOMINAL_SOURCE_DISTANCE_M = 1.0
DIAGNOSTICS_PERIOD_S = 1.0
WARNING_THROTTLE_S = 5.0
# Estimate windows of audio the subscription queues while the executor is busy.
AUDIO_QUEUE_WINDOWS = 2


class SpeechLocalizationNode(Node):

    def __init__(self):
        super().__init__('speech_localization')
        self.config = config = declare_parameters(self, SPEECH_LOCALIZATION_PARAMETERS)
        try:
            self._array = load_pepper_microphone_array()
            srp = SrpPhat(self._array.positions, SrpPhatSettings(
                config.sample_rate, config.nfft, config.angular_resolution,
                config.freq_range_min, config.freq_range_max, config.speed_of_sound))
        except (GeometryError, SettingsError) as error:
            raise StartupError(str(error)) from None
        self._localizer = Localizer(srp, config.intensity_threshold,
                                    config.confidence_threshold,
                                    config.smoothing_window if config.enable_smoothing else None)
        self._scheduler = WindowScheduler(config.num_chunks_for_localization,
                                          1.0 / config.update_rate_hz)
        self._stream_clock = StreamClock(config.sample_rate)
        self._stats = _Statistics()
        # The newest window waiting for the localizer; a newer one replaces it when the
        # localizer is still busy (that window is counted as dropped).
        self._pending: Optional[AudioWindow] = None
        self._pending_lock = threading.Lock()

        self._outputs = {
            'azimuth': self.create_publisher(Float32, '/speech_localization/azimuth', 10),
            'direction': self.create_publisher(Vector3Stamped,
                                               '/speech_localization/direction', 10),
            'confidence': self.create_publisher(Float32, '/speech_localization/confidence', 10),
            'source_pose': self.create_publisher(PoseStamped,
                                                 '/speech_localization/source_pose', 10),
            'visualization': self.create_publisher(Marker,
                                                   '/speech_localization/visualization', 10),
        }
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self._localize_request = self.create_guard_condition(
            self._localize_pending, callback_group=MutuallyExclusiveCallbackGroup())
        watch_live_parameters(self, SPEECH_LOCALIZATION_PARAMETERS, config,
                              self._apply_parameters)
        # Last, so that the node is ready once it subscribes (replay waits for this).
        self.create_subscription(
            AudioBuffer, config.microphone_topic, self._on_audio,
            audio_subscription_qos(AUDIO_QUEUE_WINDOWS * config.num_chunks_for_localization))
        self.get_logger().info(
            f'speech_localization listening on {config.microphone_topic}: microphones '
            f'{", ".join(self._array.names)} in frame {self._array.frame_id}; SRP-PHAT over '
            f'{config.angular_resolution} azimuths, {config.freq_range_min}-'
            f'{config.freq_range_max} Hz, {config.num_chunks_for_localization} messages per '
            f'estimate at {config.update_rate_hz:g} Hz')

    def _apply_parameters(self, config, _changes) -> None:
        self._localizer.intensity_threshold = config.intensity_threshold
        self._localizer.confidence_threshold = config.confidence_threshold

    # -- receiving audio (default callback group) ----------------------------------------

    def _on_audio(self, message: AudioBuffer) -> None:
        self._stats.count('messages')
        try:
            samples = decode_buffer(message.data, message.channel_map, message.frequency,
                                    self._array.channels, self.config.sample_rate)
        except AudioFormatError as error:
            self._stats.bad_buffer(str(error))
            self.get_logger().warning(str(error), throttle_duration_sec=WARNING_THROTTLE_S)
            return
        reading = self._stream_clock.observe(Time.from_msg(message.header.stamp).nanoseconds,
                                      samples.shape[1])
        chunk = AudioChunk(samples, self.config.sample_rate, reading.start_ns)
        if reading.gap:
            gap = reading.gap
            self._stats.count('gaps')
            self._scheduler.restart_after_gap(gap.retimed_buffers, round(gap.missing_s * 1e9))
            self.get_logger().warning(
                f'audio discontinuity of {gap.missing_s * 1e3:+.0f} ms, '
                f'{gap.retimed_buffers + 1} buffer(s) ago (messages lost, or a driver stall); '
                'accumulation restarted after it', throttle_duration_sec=WARNING_THROTTLE_S)
        window = self._scheduler.add(chunk)
        if window is None:
            return
        if window.samples.shape[1] < self.config.nfft:
            self.get_logger().warning(
                f'{window.samples.shape[1]} samples per estimate is fewer than nfft '
                f'{self.config.nfft}; raise num_chunks_for_localization',
                throttle_duration_sec=WARNING_THROTTLE_S)
            return
        with self._pending_lock:
            if self._pending is not None:
                self._stats.count('dropped_busy')
                if not self._pending.continues_previous:   # keep the break for smoothing
                    window = replace(window, continues_previous=False)
            self._pending = window
        self._localize_request.trigger()

    # -- localizing (its own callback group) ---------------------------------------------

    def _localize_pending(self) -> None:
        with self._pending_lock:
            window, self._pending = self._pending, None
        if window is None:
            return
        started = time.perf_counter()
        result = self._localizer.process(window.samples, window.continues_previous)
        self._stats.estimated(result.verdict, time.perf_counter() - started)
        if result.verdict == 'accepted':
            self._publish(result, window)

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

    # -- diagnostics (default callback group) --------------------------------------------

    def _publish_diagnostics(self) -> None:
        report = self._stats.report()
        problems = []
        if not report['period_messages']:
            problems.append(f'no audio on {self.config.microphone_topic}')
        if report['period_bad_buffers']:
            problems.append(f'bad audio buffers: {report["last_problem"]}')
        if report['period_gaps']:
            problems.append('audio discontinuities')
        if report['period_dropped_busy']:
            problems.append('localizer too slow for update_rate_hz; windows dropped')
        values = {
            'audio messages per second': report['period_messages'] / DIAGNOSTICS_PERIOD_S,
            'bad buffers': report['bad_buffers'],
            'last bad buffer': report['last_problem'] or 'none',
            'audio discontinuities': report['gaps'],
            'estimates published': report['accepted'],
            'estimates discarded (low confidence)': report['low_confidence'],
            'windows below intensity_threshold': report['quiet'],
            'windows dropped (localizer busy)': report['dropped_busy'],
            'compute time per estimate mean (ms)': report['mean_compute_ms'],
            'compute time per estimate max (ms)': report['max_compute_ms'],
        }
        status = DiagnosticStatus(
            level=DiagnosticStatus.WARN if problems else DiagnosticStatus.OK,
            name='speech_localization: sound source localization',
            hardware_id='pepper_head_microphones',
            message='; '.join(problems) or 'localizing',
            values=[KeyValue(key=key, value=_format(value)) for key, value in values.items()])
        self._diagnostics.publish(DiagnosticArray(header=Header(stamp=self.get_clock().now()
                                                                .to_msg()), status=[status]))


def _format(value) -> str:
    return f'{value:.2f}' if isinstance(value, float) else str(value)


class _Statistics:
    """Counters shared by the audio and localizer callbacks; totals plus the last period."""

    _TOTALS = ('messages', 'bad_buffers', 'gaps', 'dropped_busy', 'accepted',
               'low_confidence', 'quiet')

    def __init__(self):
        self._lock = threading.Lock()
        self._totals = dict.fromkeys(self._TOTALS, 0)
        self._period = dict(self._totals)
        self._compute_s = []
        self._last_problem = ''

    def count(self, name: str) -> None:
        with self._lock:
            self._totals[name] += 1
            self._period[name] += 1

    def bad_buffer(self, problem: str) -> None:
        self.count('bad_buffers')
        with self._lock:
            self._last_problem = problem

    def estimated(self, verdict: str, compute_s: float) -> None:
        self.count(verdict)
        if verdict != 'quiet':   # only windows that went through SRP-PHAT
            with self._lock:
                self._compute_s.append(compute_s)

    def report(self) -> dict:
        """Totals, `period_*` counts since the last report, compute times; starts a period."""
        with self._lock:
            compute_ms = [1e3 * s for s in self._compute_s]
            report = dict(self._totals, last_problem=self._last_problem,
                          mean_compute_ms=sum(compute_ms) / len(compute_ms) if compute_ms
                          else 'none this period',
                          max_compute_ms=max(compute_ms, default='none this period'),
                          **{f'period_{k}': v for k, v in self._period.items()})
            self._period = dict.fromkeys(self._TOTALS, 0)
            self._compute_s = []
        return report
