"""The speech_recognition node: Pepper's microphone audio to verbatim transcriptions.

A thin ROS shell around plain modules: audio_input decodes the AudioBuffer, speech_front_end
resamples, gates, runs Silero VAD and cuts segments, segment_transcriber runs faster-whisper
(after the denoiser, when enabled) on a worker thread. Two modes (`action_server`):
- action: each /speech_recognition_action goal listens for one utterance;
- continuous: every utterance is published on /speech_event/text.
In both modes each transcript is also published with its time span in the audio's clock
(/speech_event/utterance, dec_interfaces/Utterance: stream_timeline times the segmenter's
stream positions from the stream clock's readings).
/speech_event/set_enabled pauses and resumes the processing in either mode; an utterance in
progress when it pauses is cut there and still transcribed.

Threads: the audio subscription has a mutually exclusive callback group of its own, so audio
is taken in order and never waits behind the action server, whose execute callback blocks
until its goal ends (a reentrant group, so that cancel requests and a second goal's
rejection get through meanwhile); the service and the diagnostics timer share a third group.
"""

import math
import threading
import time
from collections import deque
from dataclasses import replace
from typing import Optional

import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.time import Time
from std_msgs.msg import Float32, Header, String
from std_srvs.srv import SetBool

from dec_common.core.problem_log import ProblemLog
from dec_common.core.stamps import stamp_ns
from dec_common.core.startup_error import StartupError
from dec_common.managed_node import ManagedNode
from dec_interfaces.action import SpeechRecognition
from dec_interfaces.msg import Utterance
from naoqi_bridge_msgs.msg import AudioBuffer
from speech_event import topics
from speech_event.audio_qos import audio_subscription_qos
from speech_event.core import speech_recognition_setup as setup
from speech_event.core.audio_input import AudioFormatError, decode_buffer, microphone_ids
from speech_event.core.beamformer import ArrayRecorder
from speech_event.core.listen_goal import SPEECH, TRANSCRIBING, WAITING, ListenGoal
from speech_event.core.noise_covariance import NoiseLearner
from speech_event.core.segment_transcriber import SegmentTranscriber, ends_sentence
from speech_event.core.speech_front_end import SpeechFrontEnd
from speech_event.core.speech_segmenter import (SegmentDiscarded, SegmentEnded, SpeechPaused,
                                           SpeechResumed, SpeechStarted)
from speech_event.core.stream_clock import StreamClock
from speech_event.core.stream_timeline import StreamTimeline
from speech_event.recognition_diagnostics import RecognitionStats, recognition_report
from speech_event.speech_event_parameters import SPEECH_RECOGNITION_PARAMETERS

# Sensor-data QoS, deep enough for a few seconds of audio should the callback be held up
# (4096-sample messages come at 11.7 Hz).
AUDIO_QOS = audio_subscription_qos(depth=50)
WARNING_THROTTLE_S = 5.0
GOAL_POLL_S = 0.05
# A goal in 'speech' longer than the longest segment plus this has lost its audio.
SPEECH_OVERRUN_S = 3.0
# How much more than the longest utterance and its lead-in the stream is kept (timed, and
# every microphone's audio for the beamformer).
TIMELINE_MARGIN_S = 30.0
# Speech resuming in a pause before the early transcript came waits this long for it (the
# transcript decides whether the speech joins the utterance; it began at least
# min_silence_duration_ms ago): past it, the speech joins, as without end_turn_on_sentence.
SENTENCE_VERDICT_WAIT_S = 2.0
# Noise chunks are learned from once this much more noise has followed them (Silero scores
# a soft onset low for a while), in batches of this much.
NOISE_SETTLE_S = 0.5
NOISE_BATCH_S = 0.5
# Deactivate waits this long for a goal it aborted to end (it polls every GOAL_POLL_S).
GOAL_END_WAIT_S = 2.0


class SpeechRecognitionNode(ManagedNode):

    # an action goal's callback waits for speech while audio keeps arriving (node_runner)
    CONCURRENT_CALLBACKS = True

    def __init__(self, **kwargs):
        super().__init__('speech_recognition', **kwargs)
        self._stop_requested = threading.Event()

    def configure(self) -> None:
        self.config = config = self.read_parameters(SPEECH_RECOGNITION_PARAMETERS,
                                                    self._apply_parameters)
        setup.check_configuration(config)
        denoiser = setup.load_denoiser(config) if config.noise_cleaning_enabled else None
        self._denoiser = denoiser
        vad = setup.load_vad()
        # the microphones decoded from each buffer: the array's, or the one channel
        array_channels, self._beamformer = setup.load_beamformer(config)
        self._channels = list(array_channels) if self._beamformer else [config.channel]
        # how far back the stream is kept: the longest utterance, its lead-in and more
        history_s = config.max_speech_duration_s + (config.pre_speech_buffer_ms
                                                    + config.onset_lookback_ms) / 1000 \
            + TIMELINE_MARGIN_S
        self._recorder = ArrayRecorder(len(self._channels), config.input_sample_rate,
                                       config.sample_rate, history_s) \
            if self._beamformer else None
        # the noise MVDR works against, learned from what the VAD calls non-speech
        self._noise_learner = NoiseLearner(
            self._beamformer.noise, self._recorder.span,
            round(NOISE_SETTLE_S * config.sample_rate), round(NOISE_BATCH_S * config.sample_rate)) \
            if self._beamformer is not None and self._beamformer.noise is not None else None
        self._front_end = SpeechFrontEnd(
            config.input_sample_rate, vad, setup.segmenter_config(config),
            config.intensity_threshold, config.utterance_pause_ms,
            is_complete=self._reads_complete if config.end_turn_on_sentence else None,
            on_chunk=self._on_chunk if denoiser or self._noise_learner else None)
        # keys of announced utterances whose early transcript ended a sentence, from the
        # transcriber's thread to the audio thread, which alone drives the front end
        self._sentences_ended = deque()
        whisper = setup.load_whisper(config)
        whisper.warm_up()
        self._transcriber = SegmentTranscriber(whisper, prepare=self._prepare_audio,
                                               context_window_s=config.context_window_s,
                                               context_max_turn_deg=config.context_max_turn_deg)
        self.release_on_cleanup(self._transcriber.shutdown)
        # the models and the audio history (the recorder holds about 42 s of the array)
        for holder in ('_transcriber', '_front_end', '_denoiser', '_beamformer', '_recorder',
                       '_noise_learner'):
            self.release_on_cleanup(delattr, self, holder)
        # driver stamps are arrival times: gaps are judged by sample counts (stream_clock)
        self._stream_clock = StreamClock(config.input_sample_rate)
        self._timeline = StreamTimeline(
            config.input_sample_rate, config.sample_rate,
            history_s)
        self._audio_frame_id = ''
        self._stats = RecognitionStats()
        self._previous_counts = None
        self._problems = ProblemLog(self.get_logger(), WARNING_THROTTLE_S)   # per kind
        # Guards the front end, the goal and the switches: audio, action and service threads.
        self._lock = threading.Lock()
        self._enabled = True
        self._serving = False           # active: audio taken, goals accepted
        self._was_listening = False
        self._goal: Optional[ListenGoal] = None
        self._no_goal = threading.Event()
        self._no_goal.set()
        # publishing (audio and transcriber threads) stops before the publishers go
        self._publish_lock = threading.Lock()
        self._publishing = False

        self.release_on_cleanup(self.destroy_service, self.create_service(
            SetBool, topics.SET_ENABLED, self._on_set_enabled,
            callback_group=MutuallyExclusiveCallbackGroup()))
        self.diagnostics.hardware_id = 'pepper_microphones'
        if config.action_server:
            action_server = ActionServer(
                self, SpeechRecognition, topics.RECOGNITION_ACTION, self._execute,
                goal_callback=self._on_goal, cancel_callback=self._on_cancel,
                callback_group=ReentrantCallbackGroup())
            self.release_on_cleanup(action_server.destroy)
        mode = f'action server {topics.RECOGNITION_ACTION}' if config.action_server else \
            f'continuous, publishing {topics.TEXT}'
        notches = ', '.join(f'{f:.0f}' for f in sorted(denoiser.notch_hz)) if denoiser else ''
        audio = self.resolve_topic_name(config.microphone_topic)     # as remapped
        self._summary = (
            f'{mode}; channel {config.channel} of {audio}; Whisper '
            f'{config.whisper_model_id} on {config.device}/{config.compute_type}; denoiser '
            + (f'on, notches at {notches} Hz' if denoiser else 'off'))
        self.get_logger().info(f'configured: {self._summary}')

    def activate(self) -> None:
        config = self.config
        self._probability_pub = self.create_active_publisher(Float32, topics.VAD_PROBABILITY,
                                                             10)
        self._text_pub = None if config.action_server else \
            self.create_active_publisher(String, topics.TEXT, 10)
        self._utterance_pub = self.create_active_publisher(Utterance, topics.UTTERANCE, 10)
        with self._lock:
            self._restart_stream()
            self._was_listening = False
            self._serving = True
        with self._publish_lock:
            self._publishing = True
        self.release_on_deactivate(self._stop_serving)
        # Last: the node counts as ready once it subscribes, models loaded and warmed up.
        self.create_watched_subscription(AudioBuffer, config.microphone_topic, self._on_audio,
                                         AUDIO_QOS, 'audio', 'microphone_topic',
                                         callback_group=MutuallyExclusiveCallbackGroup())
        self.log_ready(self._summary)

    def _stop_serving(self) -> None:
        """Deactivate: the utterance in progress is dropped, a goal aborted, nothing more
        published."""
        with self._lock:
            self._serving = False
            goal = self._goal
        if goal is not None:
            goal.wake()
            self._no_goal.wait(GOAL_END_WAIT_S)
        with self._publish_lock:
            self._publishing = False

    def _publish(self, publisher, message) -> None:
        with self._publish_lock:
            if self._publishing:
                publisher.publish(message)

    def _apply_parameters(self, config, _changes) -> None:
        """The VAD thresholds, from the next chunk on."""
        try:
            setup.check_configuration(config)
        except StartupError as error:
            raise ValueError(str(error)) from None
        with self._lock:
            segmenter = self._front_end.segmenter
            segmenter.config = replace(segmenter.config, speech_threshold=config.speech_threshold,
                                       neg_threshold=config.neg_threshold)
            self._front_end.intensity_threshold = config.intensity_threshold

    def on_stop_requested(self) -> None:
        """Called by the runner before the executor shuts down: a goal still waiting for
        speech ends now (the executor's shutdown waits for running callbacks)."""
        self._stop_requested.set()

    # --- audio ---------------------------------------------------------------------------

    def _on_chunk(self, start: int, end: int, chunk, is_noise: bool) -> None:
        """Each VAD chunk of the front end: the noise to the denoiser's estimate, every
        chunk's verdict to the array's noise learner (which takes the array's audio)."""
        if is_noise and self._denoiser is not None:
            self._denoiser.observe_noise(chunk)
        if self._noise_learner is not None:
            self._noise_learner.chunk(start, end, is_noise)

    def _on_audio(self, msg: AudioBuffer) -> None:
        arrival_stamp_ns = stamp_ns(msg.header.stamp)
        channels = self._channels
        if self._recorder is not None and \
                not set(channels) <= set(microphone_ids(msg.channel_map)):
            channels = [self.config.channel]
            self._problems.warn(
                f'audio buffer lacks some of the array\'s channels {self._channels} '
                f'(channel_map {list(msg.channel_map)}): utterances in it are heard on '
                f'channel {self.config.channel} alone, not beamformed')
        try:
            samples = decode_buffer(msg.data, msg.channel_map, msg.frequency,
                                    channels, self.config.input_sample_rate)
        except AudioFormatError as error:
            self._stats.add(bad_buffers=1)
            self._problems.warn(str(error))
            return
        reference = samples[channels.index(self.config.channel)]
        self._stats.add(messages=1, audio_s=reference.size / self.config.input_sample_rate)
        with self._lock:
            listening = self._listening()
            if listening and not self._was_listening:
                self._restart_stream()
            self._was_listening = listening
            if not listening:
                return
            reading = self._stream_clock.observe(arrival_stamp_ns, reference.size)
            gap = reading.gap
            if gap:
                self._stats.add(gaps=1)
                self._problems.warn(
                    f'{1e3 * gap.missing_s:+.0f} ms of audio missing, {gap.retimed_buffers + 1} '
                    'buffer(s) ago (messages lost, or a driver stall); the utterance in '
                    'progress ends here')
                self._route(self._front_end.finish())
                self._restart_stream(keep_clock=True)
            self._timeline.add_buffer(reading.start_ns, reference.size)
            self._audio_frame_id = msg.header.frame_id
            while self._sentences_ended:
                self._route(self._front_end.joiner.completed(self._sentences_ended.popleft()))
            if self._recorder is not None:
                complete = len(channels) == len(self._channels)
                self._recorder.push(samples if complete else
                                    np.zeros((len(self._channels), reference.size)), complete)
            output = self._front_end.push(reference)
            self._route(output.events)
        for probability in output.probabilities:
            self._publish(self._probability_pub, Float32(data=probability))

    def _listening(self) -> bool:
        """Whether audio is processed now (called with the lock held)."""
        return self._serving and self._enabled and (
            not self.config.action_server or self.config.vad_always_active
            or self._goal is not None)

    def _restart_stream(self, keep_clock: bool = False) -> None:
        """Forget the stream; its clock too unless it has just measured a gap in it."""
        self._front_end.reset()
        if self._recorder is not None:
            self._recorder.reset()
        if self._noise_learner is not None:
            self._noise_learner.reset()
        self._sentences_ended.clear()
        self._timeline.reset()
        self._transcriber.forget_context()
        if not keep_clock:
            self._stream_clock.reset()

    def _route(self, events) -> None:
        """Hand the segmenter's events on (called with the lock held)."""
        for event in events:
            if isinstance(event, SpeechStarted):
                self._stats.add(segments_started=1)
                if self._goal is not None:
                    self._goal.speech_started(event.number)
            elif isinstance(event, SegmentDiscarded):
                self._stats.add(segments_discarded=1)
                self.get_logger().debug(f'segment {event.number} discarded: '
                                        f'{event.speech_s:.2f} s of speech')
                if self._goal is not None:
                    self._goal.speech_discarded(event.number)
            elif self._wanted(_segment_number(event)):
                transcription = self._transcriber.handle(self._with_array_audio(event))
                if isinstance(event, SegmentEnded):
                    self._deliver(event, transcription)
                elif isinstance(event, SpeechPaused) and self.config.end_turn_on_sentence:
                    transcription.add_done_callback(
                        lambda future, key=event.segment.key:
                        self._on_early_transcript(future, key))

    def _with_array_audio(self, event):
        """A segment announced or ended, with every microphone's audio (time-major) for the
        beamformer instead of the reference channel's; as it was when they are not held."""
        if self._recorder is None or not isinstance(event, (SpeechPaused, SegmentEnded)):
            return event
        segment = event.segment
        signals = self._recorder.span(segment.end_sample - len(segment.audio),
                                      segment.end_sample)
        if signals is None:
            self._stats.add(one_microphone=int(isinstance(event, SegmentEnded)))
            return event
        return replace(event, segment=replace(segment, audio=signals.T))

    def _prepare_audio(self, segment):
        """On the transcriber's thread: the array's audio beamformed, then denoised; and the
        talker's direction (None on one microphone)."""
        audio, azimuth_deg = segment.audio, None
        if audio.ndim == 2:
            beamformed = self._beamformer(audio.T, segment.noise_samples)
            if beamformed is None:
                self._stats.add(one_microphone=1)
                self._problems.warn(
                    f'no noise learned yet and no lead-in before the utterance (the stream '
                    f'began with it): heard on channel {self.config.channel} alone, not '
                    'beamformed')
                audio = audio[:, self._channels.index(self.config.channel)]
            else:
                self._stats.add(beamformed=1)
                self._stats.set(last_azimuth_deg=beamformed.azimuth_deg)
                audio, azimuth_deg = beamformed.audio, beamformed.azimuth_deg
        return (self._denoiser(audio) if self._denoiser is not None else audio), azimuth_deg

    def _on_early_transcript(self, future, key) -> None:
        """On the transcriber's thread: a transcript that ends a sentence ends its turn at
        the next audio message, without waiting out utterance_pause_ms."""
        if not future.cancelled() and future.exception() is None and \
                ends_sentence(future.result().text):
            self._sentences_ended.append(key)

    def _reads_complete(self, utterance) -> bool:
        """Asked by the joiner (audio thread, lock held) when speech resumes in a pause before
        the early transcript said whether the utterance ended a sentence."""
        try:
            text = self._transcriber.early_text(utterance.key, SENTENCE_VERDICT_WAIT_S)
        except TimeoutError:
            self._problems.warn('speech resumed in a pause before the transcript of the '
                                f'utterance so far came (waited {SENTENCE_VERDICT_WAIT_S} s); '
                                'joining the two, as if it did not end a sentence')
            return False
        return text is not None and ends_sentence(text)

    def _wanted(self, number: int) -> bool:
        """Segments are transcribed in continuous mode, and in action mode for a goal."""
        if not self.config.action_server:
            return True
        return self._goal is not None and self._goal.wants(number)

    def _deliver(self, event: SegmentEnded, transcription) -> None:
        ended = time.monotonic()
        segment = event.segment
        span = Header(stamp=Time(nanoseconds=self._timeline.time_ns(
            segment.end_sample - len(segment.audio))).to_msg(), frame_id=self._audio_frame_id)
        end = Time(nanoseconds=self._timeline.time_ns(segment.speech_end_sample)).to_msg()
        transcription.add_done_callback(
            lambda future: self._on_transcribed(future, ended, span, end))
        if self._goal is not None:
            self._goal.segment_ended(event.segment, transcription)

    def _on_transcribed(self, future, ended: float, header: Header, end) -> None:
        """On the worker thread (or here, when the early result was ready)."""
        if future.cancelled():
            return
        error = future.exception()
        if error is not None:
            self.get_logger().error(f'transcription failed: {type(error).__name__}: {error}')
            return
        result = future.result()
        self._stats.add(segments_transcribed=1, transcription_s=result.compute_s,
                        transcribed_audio_s=result.audio_s)
        self._stats.set(last_latency_s=time.monotonic() - ended)
        self.get_logger().info(f'heard "{result.text}" ({result.audio_s:.2f} s of audio, '
                               f'transcribed in {result.compute_s:.2f} s)')
        if not result.text:
            return
        if self._text_pub is not None:
            self._publish(self._text_pub, String(data=result.text))
        self._publish(self._utterance_pub, Utterance(header=header, text=result.text,
                                                     start=header.stamp, end=end))

    # --- /speech_event/set_enabled ---------------------------------------------------------

    def _on_set_enabled(self, request, response):
        with self._lock:
            if request.data == self._enabled:
                response.message = 'already ' + ('enabled' if self._enabled else 'paused')
            elif request.data:
                self._enabled = True
                response.message = 'audio processing resumed'
            else:
                in_progress = self._front_end.joiner.open_utterance is not None
                self._route(self._front_end.finish())
                self._enabled = False
                response.message = 'audio processing paused' + (
                    '; the utterance in progress was cut here and is transcribed'
                    if in_progress else '')
        response.success = True
        self.get_logger().info(response.message)
        return response

    # --- /speech_recognition_action --------------------------------------------------------

    def _on_goal(self, request) -> GoalResponse:
        if not (math.isfinite(request.wait) and request.wait >= 0.0):
            self.get_logger().warning(f'goal rejected: wait = {request.wait} s; it must be a '
                                      'finite number of seconds >= 0')
            return GoalResponse.REJECT
        with self._lock:
            if not self._serving:
                self.get_logger().warning(
                    f'goal rejected: the node is {self.lifecycle_state}, not active (ros2 '
                    f'lifecycle set {self.get_fully_qualified_name()} activate)')
                return GoalResponse.REJECT
            if self._goal is not None:
                self.get_logger().warning('goal rejected: another goal is being served; one '
                                          'goal at a time (cancel it first)')
                return GoalResponse.REJECT
            self._goal = ListenGoal()
            self._no_goal.clear()
            # an utterance already under way when the goal comes is the goal's (the VAD runs
            # between goals only with vad_always_active)
            if self._listening() and self._was_listening:
                number = self._front_end.joiner.open_utterance
                if number is not None:
                    self._goal.speech_started(number)
        return GoalResponse.ACCEPT

    def _on_cancel(self, _goal_handle) -> CancelResponse:
        goal = self._goal
        if goal is not None:
            goal.wake()
        return CancelResponse.ACCEPT

    def _execute(self, goal_handle):
        goal = self._goal
        try:
            return self._listen(goal_handle, goal, goal_handle.request.wait)
        finally:
            with self._lock:
                self._goal = None
            self._no_goal.set()

    def _listen(self, goal_handle, goal: ListenGoal, wait_s: float):
        deadline = time.monotonic() + wait_s
        longest_speech_s = self.config.max_speech_duration_s + \
            self.config.min_silence_duration_ms / 1000 + SPEECH_OVERRUN_S
        reported, speech_since = 0, None
        while True:
            status = goal.status
            for passed in goal.statuses_after(reported):
                goal_handle.publish_feedback(SpeechRecognition.Feedback(status=passed))
                reported += 1
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                self.get_logger().info(f'goal canceled (status was {status})')
                return SpeechRecognition.Result()
            if self._shutting_down() or not self._serving:
                goal_handle.abort()
                self.get_logger().warning(
                    f'goal aborted (status was {status}): the node is ' +
                    ('shutting down' if self._shutting_down() else 'deactivated'))
                return SpeechRecognition.Result()
            now = time.monotonic()
            if status == WAITING:
                speech_since = None
                if now >= deadline:
                    goal_handle.succeed()
                    self.get_logger().info(f'no speech within {wait_s:.1f} s')
                    return SpeechRecognition.Result(speech_detected=False)
            elif status == SPEECH:
                speech_since = speech_since or now
                if now - speech_since > longest_speech_s:
                    goal_handle.abort()
                    self.get_logger().error('goal aborted: the audio stopped during speech')
                    return SpeechRecognition.Result(speech_detected=True)
            elif status == TRANSCRIBING and goal.transcription.done():
                return self._goal_result(goal_handle, goal)
            goal.wait(GOAL_POLL_S)

    def _goal_result(self, goal_handle, goal: ListenGoal):
        future = goal.transcription
        if future.cancelled() or future.exception() is not None:
            goal_handle.abort()        # a failure is logged by _on_transcribed
            return SpeechRecognition.Result(speech_detected=True)
        transcription = future.result()
        goal_handle.succeed()
        return SpeechRecognition.Result(
            transcription=transcription.text, speech_detected=True,
            audio_duration=transcription.audio_s, transcription_time=transcription.compute_s)

    def _shutting_down(self) -> bool:
        return self._stop_requested.is_set()

    # --- /diagnostics ----------------------------------------------------------------------

    def health(self):
        cost = self._front_end.cost
        self._stats.set(vad_chunks=cost.chunks, vad_gated=cost.gated, vad_s=cost.seconds,
                        early_results_used=self._transcriber.early_results_used,
                        noise_learned_s=self._noise_learner.covariance.noise_s
                        if self._noise_learner is not None else 0.0)
        counts = self._stats.snapshot()
        mode = 'action' if self.config.action_server else 'continuous'
        report = recognition_report(counts, self._previous_counts, self.DIAGNOSTICS_PERIOD_S,
                                    self._enabled, mode)
        self._previous_counts = counts
        return report


def _segment_number(event) -> int:
    if isinstance(event, SpeechResumed):
        return event.number
    if isinstance(event, (SpeechPaused, SegmentEnded)):
        return event.segment.number
    raise TypeError(f'unexpected segmenter event {event!r}')
