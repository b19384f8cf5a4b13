# speech_event_configuration.yaml: parameters of the speech_event nodes, one group per node name; load with --ros-args --params-file speech_event_configuration.yaml.
# Mirrors the parameter table in the package; floats must be written with a decimal point.
speech_recognition:
  ros__parameters:
    # Topic of the raw audio stream (naoqi_bridge_msgs/AudioBuffer).
    microphone_topic: "/naoqi_driver/audio"
    # Microphone the VAD listens to (and Whisper hears, with beamformer channel), as an
    # AudioBuffer channel id (looked up in each message's channel_map): 0 front-left, 2
    # front-right, 3 rear-left, 5 rear-right on Pepper. Range 0 to 9.
    channel: 0
    # What Whisper hears: mvdr steers the four microphones at the speaker against the noise
    # learned between utterances (until a second of it is heard, the utterance's own lead-in),
    # so the robot's fan is neither steered at nor passed; delay_and_sum steers at the
    # utterance's loudest direction and averages; channel: the microphone 'channel' alone. The
    # VAD always listens to 'channel'; an utterance for which some microphone was missing, or
    # (mvdr) with neither learned noise nor 32 ms of lead-in, is heard on that one, with a
    # warning. One of: mvdr, delay_and_sum, channel.
    beamformer: "mvdr"
    # A WAV of the robot with nobody speaking (30 s of its fans), one channel per microphone in
    # the geometry file's order, as audio_recorder writes it; relative to the package share
    # directory, or absolute. Seeds the noise learned between utterances, so that the first
    # utterance is already heard against it; empty: learned from the audio alone.
    array_noise_recording: ""
    # Seconds of non-speech audio over which the learned noise forgets: the robot's fans change
    # slowly. Range 1.0 to 3600.0.
    array_noise_time_constant_s: 30.0
    # Sample rate (Hz) of the incoming audio; buffers at another rate are skipped with a
    # warning. Range 8000 to 192000.
    input_sample_rate: 48000
    # Sample rate (Hz) after resampling, as Silero VAD and Whisper need. One of: 16000.
    sample_rate: 16000
    # Inference device for faster-whisper. One of: cpu, cuda, auto.
    device: cpu
    # Numerical precision for faster-whisper (float16 needs cuda). One of: int8, int8_float16,
    # int8_float32, float16, float32, bfloat16, default.
    compute_type: int8
    # Language code passed to Whisper.
    language: en
    # faster-whisper model: a CTranslate2 directory (absolute, or a name in the package's
    # installed models/ folder) or a Hugging Face model id, e.g. the robot's
    # deepdml/faster-whisper-large-v3-turbo-ct2 (with device: cuda, compute_type: float16).
    whisper_model_id: faster-whisper-tiny.en
    # Words and phrases the deployment expects (the robot's name, places, commands),
    # comma-separated, e.g. 'Pepper, Kigali, follow me': given to Whisper as the previous text
    # of its prompt, each entry a sentence, also for an utterance transcribed with context (a
    # transcript that copies them is decoded again without); empty: none.
    hotwords: ""
    # A text file of more such names and phrases, one per line (# starts a comment), joined to
    # hotwords at configure; empty: none. Together they must fit half of Whisper's prompt (223
    # tokens, about 100 names).
    vocabulary_file: ""
    # Seconds of audio Whisper's encoder is given: the utterance and silence after it (a longer
    # utterance, all of it); 30.0 is Whisper's own window, 20.0 costs a third as much with the
    # same text (tiny.en), below about 10 the decoder repeats itself. Range 10.0 to 30.0.
    whisper_window_s: 20.0
    # VAD probability at or above which speech onset is declared. Range 0.0 to 1.0. Can be set
    # at run time.
    speech_threshold: 0.7
    # VAD probability below which silence starts; at most speech_threshold. Range 0.0 to 1.0.
    # Can be set at run time.
    neg_threshold: 0.35
    # Silence (ms) that closes a speech segment. Range 32 to 10000.
    min_silence_duration_ms: 400
    # Longest pause (ms) inside one utterance: speech segments following each other with
    # shorter pauses are joined and transcribed as one, published once the silence after the
    # last reaches this; at most min_silence_duration_ms, every segment is an utterance. Range
    # 32 to 10000.
    utterance_pause_ms: 800
    # An utterance whose transcript so far ends a sentence (Whisper writes . ? or !) ends once
    # min_silence_duration_ms of silence is heard, without waiting out utterance_pause_ms;
    # speech resuming within the pause is then the next utterance. false: every utterance waits
    # utterance_pause_ms.
    end_turn_on_sentence: true
    # Shortest speech segment (s) kept; shorter ones are discarded. Range 0.0 to 60.0.
    min_speech_duration: 0.3
    # Longest speech segment (s); longer ones are cut there. Range 0.5 to 60.0.
    max_speech_duration_s: 10.0
    # Audio (ms) before the onset prepended to each segment. Range 0 to 5000.
    pre_speech_buffer_ms: 800
    # The pre-speech buffer is taken before the earliest chunk of this many ms before the onset
    # whose probability reached neg_threshold (a turn's first, soft words, which Silero scores
    # between the thresholds in steady fan noise); 0: before the onset chunk. Range 0 to 5000.
    onset_lookback_ms: 1500
    # RMS gate (full scale 1.0): quieter chunks skip the VAD. Range 0.0 to 1.0. Can be set at
    # run time.
    intensity_threshold: 0.001
    # true: serve /speech_recognition_action; false: publish every transcription on
    # /speech_event/text.
    action_server: true
    # Run the VAD while no action goal is active, so an onset just before a goal is not missed.
    vad_always_active: true
    # Denoise each speech segment before transcription.
    noise_cleaning_enabled: false
    # Noise profile (.npy, written by scripts/make_noise_profile) for the denoiser; relative
    # paths are taken from the speech_event package share directory.
    noise_profile_path: data/noise_profile.npy
    # Weight (0-1) of the rolling noise estimate against the static profile. Range 0.0 to 1.0.
    noise_alpha: 0.5
    # An utterance beginning at most this many seconds after the previous one ended is
    # transcribed with it as context (its text forced as the prefix), when it comes from about
    # the same direction (context_max_turn_deg): fewer errors on one voice, about 0.1 s more
    # per utterance with tiny.en; 0 disables. Range 0.0 to 60.0.
    context_window_s: 10.0
    # The previous utterance is context only if its talker was at most this many degrees from
    # this one (the beamformer's directions; with beamformer channel, direction is unknown and
    # not checked): another talker's voice and words mislead Whisper. 180.0: any direction.
    # Range 0.0 to 180.0.
    context_max_turn_deg: 60.0
    # Configure and activate the node at start-up, as a plain node starts. false: it waits
    # unconfigured for a lifecycle manager or `ros2 lifecycle set <node> configure`, then
    # `activate`.
    autostart: true

speech_localization:
  ros__parameters:
    # Topic of the raw audio stream (naoqi_bridge_msgs/AudioBuffer).
    microphone_topic: "/naoqi_driver/audio"
    # Sample rate (Hz) of the incoming audio. Range 8000 to 192000.
    sample_rate: 48000
    # Speed of sound (m/s). Range 300.0 to 400.0.
    speed_of_sound: 343.0
    # FFT size of the Hann-windowed STFT. Range 64 to 16384.
    nfft: 1024
    # Number of candidate azimuths spread evenly over 360 degrees. Range 4 to 3600.
    angular_resolution: 36
    # Lower band limit (Hz) of SRP-PHAT. Range 0 to 24000.
    freq_range_min: 500
    # Upper band limit (Hz) of SRP-PHAT. Range 0 to 24000.
    freq_range_max: 2500
    # Audio per estimate, in the spec's 4096-sample chunks (6: 0.51 s at 48 kHz), whatever the
    # size of the driver's buffers. Range 1 to 100.
    num_chunks_for_localization: 6
    # Target rate (Hz) of published estimates. Range 0.1 to 50.0.
    update_rate_hz: 2.0
    # Estimates whose confidence (peak - mean) / mean is lower are discarded. Range 0.0 to
    # 100.0. Can be set at run time.
    confidence_threshold: 0.15
    # RMS gate (full scale 1.0): quieter audio is not localised. Range 0.0 to 1.0. Can be set
    # at run time.
    intensity_threshold: 0.001
    # Smooth the azimuth with a circular mean over recent estimates.
    enable_smoothing: true
    # Number of estimates in the circular mean. Range 1 to 100.
    smoothing_window: 5
    # Microphone the speech gate's VAD listens to, as an AudioBuffer channel id of the array: 0
    # front-left, 2 front-right, 3 rear-left, 5 rear-right. Range 0 to 9.
    channel: 0
    # A window is localised only if Silero VAD scores four 32 ms chunks of it at least this, so
    # the robot's fan alone gives no estimate; the other windows are the noise learned for
    # noise_whitening. 0.0: no gate, every window loud enough is localised (the spec's node).
    # Range 0.0 to 1.0.
    speech_gate_threshold: 0.5
    # Locate against the robot's noise learned from the windows without speech (noise-whitened
    # SRP-PHAT), so the fan inside the head is not steered at; plain SRP-PHAT until half a
    # second of it is learned (it is learned through the speech gate: with
    # speech_gate_threshold 0.0 only array_noise_recording gives it). false: plain SRP-PHAT.
    noise_whitening: true
    # A WAV of the robot with nobody speaking (30 s of its fans), one channel per microphone in
    # the geometry file's order, as audio_recorder writes it; relative to the package share
    # directory, or absolute. Seeds the noise learned between utterances, so that the first
    # utterance is already heard against it; empty: learned from the audio alone.
    array_noise_recording: ""
    # Seconds of non-speech audio over which the learned noise forgets: the robot's fans change
    # slowly. Range 1.0 to 3600.0.
    array_noise_time_constant_s: 30.0
    # Configure and activate the node at start-up, as a plain node starts. false: it waits
    # unconfigured for a lifecycle manager or `ros2 lifecycle set <node> configure`, then
    # `activate`.
    autostart: true

# beyond the spec, not in the robot launch file: each transcript tied to a person track
speaker_matching:
  ros__parameters:
    # Camera source: realsense or pepper subscribe to that camera's topics; any other value
    # reads the RealSense topic names from a replayed bag.
    camera: realsense
    # [x, y, z] (m) of the colour camera's optical origin in Pepper's Head frame (x forward, y
    # left, z up); the default is the pose of Pepper's forehead camera: measure the RealSense
    # mount on the robot and set it here. Range -1.0 to 1.0.
    camera_translation: [0.0868, 0.0, 0.0631]
    # [roll, pitch, yaw] (degrees) of the camera's body axes (x forward, y left, z up) in the
    # Head frame; pitch > 0 tilts it down. Range -180.0 to 180.0.
    camera_rpy_deg: [0.0, 0.0, 0.0]
    # Largest difference in azimuth (degrees) between the sound and a person for the person to
    # be the speaker; nobody matches beyond it. Range 0.0 to 180.0.
    tolerance_deg: 15.0
    # Localization estimates stamped up to this long (s) before the utterance starts or after
    # it ends count towards its direction (half an estimate window: a window centred outside
    # the span still hears it). Range 0.0 to 5.0.
    localization_margin_s: 0.25
    # Person tracks seen up to this long (s) before the utterance starts or after it ends are
    # candidates. Range 0.0 to 10.0.
    person_margin_s: 1.0
    # A track without a valid depth is compared by the bearing of its box centre (from the
    # camera's colour CameraInfo); false: such tracks are skipped.
    use_image_bearing: true
    # Estimates and person tracks are kept this long (s) back from the newest, for utterances
    # transcribed late. Range 1.0 to 600.0.
    history_s: 30.0
    # Configure and activate the node at start-up, as a plain node starts. false: it waits
    # unconfigured for a lifecycle manager or `ros2 lifecycle set <node> configure`, then
    # `activate`.
    autostart: true

audio_recorder:
  ros__parameters:
    # Topic of the raw audio stream (naoqi_bridge_msgs/AudioBuffer).
    microphone_topic: "/naoqi_driver/audio"
    # Path prefix of the WAV files written.
    output_prefix: "/tmp/speech_event_recording"
    # Longest recording (s); the files are finalised when it is reached. Range 0.1 to 86400.0.
    max_duration_s: 60.0
    # Write one mono WAV per microphone instead of one multi-channel WAV.
    split_channels: false
    # Configure and activate the node at start-up, as a plain node starts. false: it waits
    # unconfigured for a lifecycle manager or `ros2 lifecycle set <node> configure`, then
    # `activate`.
    autostart: true
