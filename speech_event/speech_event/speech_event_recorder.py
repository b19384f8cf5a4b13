"""The audio_recorder node: Pepper's microphone stream to WAV files, for data collection.

One 4-channel WAV `<output_prefix>.wav` with the microphones in the order of the geometry
file (data/pepper_microphones.yaml), or with split_channels one mono
`<output_prefix>_<microphone>.wav` each. The files are created by configure (an unwritable
path fails it, so start-up) and finalised on reaching max_duration_s, at cleanup or on
shutdown; while inactive nothing is recorded, and activate goes on in the same files.
"""

from typing import Optional

from naoqi_bridge_msgs.msg import AudioBuffer

from dec_common.core.stamps import stamp_ns
from dec_common.core.startup_error import StartupError
from dec_common.diagnostics import OK
from dec_common.managed_node import ManagedNode
from speech_event.audio_qos import audio_subscription_qos
from speech_event.core.audio_input import AudioFormatError, deinterleave
from speech_event.core.microphone_array import GeometryError, load_pepper_microphone_array
from speech_event.core.stream_clock import StreamClock
from speech_event.core.wav_recording import WavRecording, recording_paths
from speech_event.speech_event_parameters import AUDIO_RECORDER_PARAMETERS

WARNING_THROTTLE_S = 5.0
# Messages queued while a write is slow (4 s of Pepper audio): a recording must not skip.
AUDIO_QUEUE_DEPTH = 48


class AudioRecorderNode(ManagedNode):

    def __init__(self, **kwargs):
        super().__init__('audio_recorder', **kwargs)

    def configure(self) -> None:
        self.config = config = self.read_parameters(AUDIO_RECORDER_PARAMETERS)
        try:
            self._array = load_pepper_microphone_array()
        except GeometryError as error:
            raise StartupError(str(error)) from None
        self._paths = recording_paths(config.output_prefix, self._array.names,
                                      config.split_channels)
        try:
            self._recording = WavRecording(self._paths, len(self._array.names),
                                           config.max_duration_s)
        except OSError as error:
            raise StartupError(f"parameter 'output_prefix': {error}") from None
        self.release_on_cleanup(self._finish_if_recording)
        self.diagnostics.hardware_id = 'pepper_microphones'

    def activate(self) -> None:
        # at the recording's rate, once known; a pause is joined without a warning
        self._stream_clock: Optional[StreamClock] = None
        # Last, so that the node is ready once it subscribes (replay waits for this).
        self.create_watched_subscription(AudioBuffer, self.config.microphone_topic,
                                         self._on_audio, audio_subscription_qos(AUDIO_QUEUE_DEPTH),
                                         'audio', 'microphone_topic')
        self.release_on_deactivate(self.get_logger().info, 'recording paused (inactive)')
        self.log_ready(
            f'recording {self.resolve_topic_name(self.config.microphone_topic)} to '
            f'{", ".join(map(str, self._paths))} (microphones {", ".join(self._array.names)}),'
            f' at most {self.config.max_duration_s:g} s')

    def health(self):
        recording = self._recording
        state = 'finalised' if recording.closed else 'recording'
        return OK, state, {'frames written': recording.frames_written,
                           'sample rate': recording.sample_rate or 'not yet known'}

    def _on_audio(self, message: AudioBuffer) -> None:
        if self._recording.closed:
            return
        try:
            pcm = deinterleave(message.data, message.channel_map, self._array.channels)
        except AudioFormatError as error:
            self.get_logger().warning(str(error), throttle_duration_sec=WARNING_THROTTLE_S)
            return
        problem = self._rate_problem(message.frequency)
        if problem:
            self.get_logger().warning(problem, throttle_duration_sec=WARNING_THROTTLE_S)
            return
        self._stream_clock = self._stream_clock or StreamClock(message.frequency)
        gap = self._stream_clock.observe(stamp_ns(message.header.stamp),
                                  pcm.shape[1]).gap
        if gap:
            self.get_logger().warning(
                f'audio discontinuity of {gap.missing_s * 1e3:+.0f} ms; the recording joins '
                'the audio on both sides without filling it',
                throttle_duration_sec=WARNING_THROTTLE_S)
        try:
            self._recording.write(pcm, message.frequency)
        except OSError as error:
            self.get_logger().error(f'writing failed ({error}); recording stopped')
            self._finish()
            return
        if self._recording.closed:
            self.get_logger().info(f'max_duration_s {self.config.max_duration_s:g} s reached')
            self._finish()

    def _rate_problem(self, frequency: int) -> str:
        if frequency <= 0:
            return f'audio buffer with a sample rate of {frequency} Hz; skipped'
        recording_rate = self._recording.sample_rate
        if recording_rate is not None and frequency != recording_rate:
            return (f'audio at {frequency} Hz, the recording is at {recording_rate} Hz; '
                    'buffer skipped')
        return ''

    def _finish_if_recording(self) -> None:
        if not self._recording.closed:
            self._finish()

    def _finish(self) -> None:
        if self._recording.close():
            recording = self._recording
            self.get_logger().info(
                f'recording finalised: {recording.frames_written} frames at '
                f'{recording.sample_rate} Hz in {", ".join(map(str, recording.paths))}')
        else:
            self.get_logger().warning('no audio was received; no recording written')
