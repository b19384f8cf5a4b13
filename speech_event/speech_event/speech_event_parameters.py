"""The parameters of the speech_event nodes (spec Tables 9 and 10, and speaker_matching's,
beyond the spec), declared once.

config/speech_event_configuration.yaml mirrors these tables, one group per node name.
"""

from dec_common.core.camera_parameters import CAMERA_PARAMETER
from dec_common.core.lifecycle_parameters import AUTOSTART_PARAMETER
from dec_common.core.parameter_spec import ParameterSpec
from speech_event import topics

_AUDIO_TOPIC = ParameterSpec(
    'microphone_topic', topics.MICROPHONE,
    'Topic of the raw audio stream (naoqi_bridge_msgs/AudioBuffer).')

# The robot's own noise as the array hears it (core/noise_covariance.py), for both nodes.
_ARRAY_NOISE_RECORDING = ParameterSpec(
    'array_noise_recording', '',
    'A WAV of the robot with nobody speaking (30 s of its fans), one channel per microphone '
    "in the geometry file's order, as audio_recorder writes it; relative to the package share "
    'directory, or absolute. Seeds the noise learned between utterances, so that the first '
    'utterance is already heard against it; empty: learned from the audio alone.')
_ARRAY_NOISE_TIME_CONSTANT = ParameterSpec(
    'array_noise_time_constant_s', 30.0,
    "Seconds of non-speech audio over which the learned noise forgets: the robot's fans "
    'change slowly.', minimum=1.0, maximum=3600.0)

SPEECH_RECOGNITION_PARAMETERS = (
    _AUDIO_TOPIC,
    ParameterSpec('channel', 0,
                  'Microphone the VAD listens to (and Whisper hears, with beamformer channel), '
                  "as an AudioBuffer channel id (looked up in each message's channel_map): "
                  '0 front-left, 2 front-right, 3 rear-left, 5 rear-right on Pepper.',
                  minimum=0, maximum=9),
    ParameterSpec('beamformer', 'mvdr',
                  'What Whisper hears: mvdr steers the four microphones at the speaker '
                  'against the noise learned between utterances (until a second of it is '
                  "heard, the utterance's own lead-in), so the robot's fan is neither steered "
                  'at nor passed; delay_and_sum '
                  "steers at the utterance's loudest direction and averages; channel: the "
                  "microphone 'channel' alone. The VAD always listens to 'channel'; an "
                  'utterance for which some microphone was missing, or (mvdr) with neither '
                  'learned noise nor 32 ms of lead-in, is heard on that one, with a warning.',
                  choices=('mvdr', 'delay_and_sum', 'channel')),
    _ARRAY_NOISE_RECORDING,
    _ARRAY_NOISE_TIME_CONSTANT,
    ParameterSpec('input_sample_rate', 48000,
                  'Sample rate (Hz) of the incoming audio; buffers at another rate are '
                  'skipped with a warning.', minimum=8000, maximum=192000),
    ParameterSpec('sample_rate', 16000,
                  'Sample rate (Hz) after resampling, as Silero VAD and Whisper need.',
                  choices=(16000,)),
    ParameterSpec('device', 'cpu', 'Inference device for faster-whisper.',
                  choices=('cpu', 'cuda', 'auto')),
    ParameterSpec('compute_type', 'int8', 'Numerical precision for faster-whisper '
                  '(float16 needs cuda).',
                  choices=('int8', 'int8_float16', 'int8_float32', 'float16', 'float32',
                           'bfloat16', 'default')),
    ParameterSpec('language', 'en', 'Language code passed to Whisper.'),
    ParameterSpec('whisper_model_id', 'faster-whisper-tiny.en',
                  'faster-whisper model: a CTranslate2 directory (absolute, or a name in the '
                  "package's installed models/ folder) or a Hugging Face model id, e.g. "
                  "the robot's deepdml/faster-whisper-large-v3-turbo-ct2 (with device: cuda, "
                  'compute_type: float16).'),
    ParameterSpec('hotwords', '',
                  "Words and phrases the deployment expects (the robot's name, places, "
                  "commands), comma-separated, e.g. 'Pepper, Kigali, follow me': given to "
                  "Whisper as the previous text of its prompt, each entry a sentence, also for "
                  'an utterance transcribed with context (a transcript that copies them is '
                  'decoded again without); empty: none.'),
    ParameterSpec('vocabulary_file', '',
                  'A text file of more such names and phrases, one per line (# starts a '
                  'comment), joined to hotwords at configure; empty: none. Together they must '
                  'fit half of Whisper\'s prompt (223 tokens, about 100 names).'),
    ParameterSpec('whisper_window_s', 20.0,
                  "Seconds of audio Whisper's encoder is given: the utterance and silence after "
                  "it (a longer utterance, all of it); 30.0 is Whisper's own window, 20.0 costs "
                  'a third as much with the same text (tiny.en), below about 10 the decoder '
                  'repeats itself.',
                  minimum=10.0, maximum=30.0),
    ParameterSpec('speech_threshold', 0.7,
                  'VAD probability at or above which speech onset is declared.',
                  minimum=0.0, maximum=1.0, live=True),
    ParameterSpec('neg_threshold', 0.35,
                  'VAD probability below which silence starts; at most speech_threshold.',
                  minimum=0.0, maximum=1.0, live=True),
    ParameterSpec('min_silence_duration_ms', 400,
                  'Silence (ms) that closes a speech segment.', minimum=32, maximum=10000),
    ParameterSpec('utterance_pause_ms', 800,
                  'Longest pause (ms) inside one utterance: speech segments following each '
                  'other with shorter pauses are joined and transcribed as one, published '
                  'once the silence after the last reaches this; at most '
                  'min_silence_duration_ms, every segment is an utterance.',
                  minimum=32, maximum=10000),
    ParameterSpec('end_turn_on_sentence', True,
                  'An utterance whose transcript so far ends a sentence (Whisper writes . ? or '
                  '!) ends once min_silence_duration_ms of silence is heard, without waiting '
                  'out utterance_pause_ms; speech resuming within the pause is then the next '
                  'utterance. false: every utterance waits utterance_pause_ms.'),
    ParameterSpec('min_speech_duration', 0.3,
                  'Shortest speech segment (s) kept; shorter ones are discarded.',
                  minimum=0.0, maximum=60.0),
    ParameterSpec('max_speech_duration_s', 10.0,
                  'Longest speech segment (s); longer ones are cut there.',
                  minimum=0.5, maximum=60.0),
    ParameterSpec('pre_speech_buffer_ms', 800,
                  'Audio (ms) before the onset prepended to each segment.',
                  minimum=0, maximum=5000),
    ParameterSpec('onset_lookback_ms', 1500,
                  'The pre-speech buffer is taken before the earliest chunk of this many ms '
                  'before the onset whose probability reached neg_threshold (a turn\'s first, '
                  'soft words, which Silero scores between the thresholds in steady fan noise); '
                  '0: before the onset chunk.',
                  minimum=0, maximum=5000),
    ParameterSpec('intensity_threshold', 0.001,
                  'RMS gate (full scale 1.0): quieter chunks skip the VAD.',
                  minimum=0.0, maximum=1.0, live=True),
    ParameterSpec('action_server', True,
                  'true: serve /speech_recognition_action; false: publish every '
                  'transcription on /speech_event/text.'),
    ParameterSpec('vad_always_active', True,
                  'Run the VAD while no action goal is active, so an onset just before a '
                  'goal is not missed.'),
    ParameterSpec('noise_cleaning_enabled', False,
                  'Denoise each speech segment before transcription.'),
    ParameterSpec('noise_profile_path', 'data/noise_profile.npy',
                  'Noise profile (.npy, written by scripts/make_noise_profile) for the '
                  'denoiser; relative paths are taken from the speech_event package share '
                  'directory.'),
    ParameterSpec('noise_alpha', 0.5,
                  'Weight (0-1) of the rolling noise estimate against the static profile.',
                  minimum=0.0, maximum=1.0),
    ParameterSpec('context_window_s', 10.0,
                  'An utterance beginning at most this many seconds after the previous one '
                  'ended is transcribed with it as context (its text forced as the prefix), '
                  'when it comes from about the same direction (context_max_turn_deg): fewer '
                  'errors on one voice, about 0.1 s more per utterance with tiny.en; 0 '
                  'disables.', minimum=0.0, maximum=60.0),
    ParameterSpec('context_max_turn_deg', 60.0,
                  'The previous utterance is context only if its talker was at most this many '
                  'degrees from this one (the beamformer\'s directions; with beamformer '
                  'channel, direction is unknown and not checked): another talker\'s voice '
                  'and words mislead Whisper. 180.0: any direction.',
                  minimum=0.0, maximum=180.0),
    AUTOSTART_PARAMETER,
)

SPEECH_LOCALIZATION_PARAMETERS = (
    _AUDIO_TOPIC,
    ParameterSpec('sample_rate', 48000,
                  'Sample rate (Hz) of the incoming audio.', minimum=8000, maximum=192000),
    ParameterSpec('speed_of_sound', 343.0, 'Speed of sound (m/s).',
                  minimum=300.0, maximum=400.0),
    ParameterSpec('nfft', 1024, 'FFT size of the Hann-windowed STFT.',
                  minimum=64, maximum=16384),
    ParameterSpec('angular_resolution', 36,
                  'Number of candidate azimuths spread evenly over 360 degrees.',
                  minimum=4, maximum=3600),
    ParameterSpec('freq_range_min', 500, 'Lower band limit (Hz) of SRP-PHAT.',
                  minimum=0, maximum=24000),
    ParameterSpec('freq_range_max', 2500, 'Upper band limit (Hz) of SRP-PHAT.',
                  minimum=0, maximum=24000),
    ParameterSpec('num_chunks_for_localization', 6,
                  "Audio per estimate, in the spec's 4096-sample chunks (6: 0.51 s at 48 kHz), "
                  "whatever the size of the driver's buffers.", minimum=1, maximum=100),
    ParameterSpec('update_rate_hz', 2.0, 'Target rate (Hz) of published estimates.',
                  minimum=0.1, maximum=50.0),
    ParameterSpec('confidence_threshold', 0.15,
                  'Estimates whose confidence (peak - mean) / mean is lower are discarded.',
                  minimum=0.0, maximum=100.0, live=True),
    ParameterSpec('intensity_threshold', 0.001,
                  'RMS gate (full scale 1.0): quieter audio is not localised.',
                  minimum=0.0, maximum=1.0, live=True),
    ParameterSpec('enable_smoothing', True,
                  'Smooth the azimuth with a circular mean over recent estimates.'),
    ParameterSpec('smoothing_window', 5,
                  'Number of estimates in the circular mean.', minimum=1, maximum=100),
    ParameterSpec('channel', 0,
                  "Microphone the speech gate's VAD listens to, as an AudioBuffer channel id "
                  'of the array: 0 front-left, 2 front-right, 3 rear-left, 5 rear-right.',
                  minimum=0, maximum=9),
    ParameterSpec('speech_gate_threshold', 0.5,
                  'A window is localised only if Silero VAD scores four 32 ms chunks of it at '
                  "least this, so the robot's fan alone gives no estimate; the other windows "
                  'are the noise learned for noise_whitening. 0.0: no gate, every window loud '
                  "enough is localised (the spec's node).", minimum=0.0, maximum=1.0),
    ParameterSpec('noise_whitening', True,
                  "Locate against the robot's noise learned from the windows without speech "
                  '(noise-whitened SRP-PHAT), so the fan inside the head is not steered at; '
                  'plain SRP-PHAT until half a second of it is learned (it is learned through '
                  'the speech gate: with speech_gate_threshold 0.0 only array_noise_recording '
                  'gives it). false: plain SRP-PHAT.'),
    _ARRAY_NOISE_RECORDING,
    _ARRAY_NOISE_TIME_CONSTANT,
    AUTOSTART_PARAMETER,
)

AUDIO_RECORDER_PARAMETERS = (
    _AUDIO_TOPIC,
    ParameterSpec('output_prefix', '/tmp/speech_event_recording',
                  'Path prefix of the WAV files written.'),
    ParameterSpec('max_duration_s', 60.0,
                  'Longest recording (s); the files are finalised when it is reached.',
                  minimum=0.1, maximum=86400.0),
    ParameterSpec('split_channels', False,
                  'Write one mono WAV per microphone instead of one multi-channel WAV.'),
    AUTOSTART_PARAMETER,
)

# Pepper's forehead camera (CameraTop) in the Head frame, as in Aldebaran's Pepper
# documentation and the naoqi URDF: the head-mounted colour camera's default pose.
PEPPER_HEAD_CAMERA_TRANSLATION_M = [0.0868, 0.0, 0.0631]

SPEAKER_MATCHING_PARAMETERS = (
    CAMERA_PARAMETER,
    ParameterSpec('camera_translation', PEPPER_HEAD_CAMERA_TRANSLATION_M,
                  "[x, y, z] (m) of the colour camera's optical origin in Pepper's Head frame "
                  '(x forward, y left, z up); the default is the pose of Pepper\'s forehead '
                  'camera: measure the RealSense mount on the robot and set it here.',
                  minimum=-1.0, maximum=1.0),
    ParameterSpec('camera_rpy_deg', [0.0, 0.0, 0.0],
                  "[roll, pitch, yaw] (degrees) of the camera's body axes (x forward, y left, "
                  'z up) in the Head frame; pitch > 0 tilts it down.',
                  minimum=-180.0, maximum=180.0),
    ParameterSpec('tolerance_deg', 15.0,
                  'Largest difference in azimuth (degrees) between the sound and a person for '
                  'the person to be the speaker; nobody matches beyond it.',
                  minimum=0.0, maximum=180.0),
    ParameterSpec('localization_margin_s', 0.25,
                  'Localization estimates stamped up to this long (s) before the utterance '
                  'starts or after it ends count towards its direction (half an estimate '
                  'window: a window centred outside the span still hears it).',
                  minimum=0.0, maximum=5.0),
    ParameterSpec('person_margin_s', 1.0,
                  'Person tracks seen up to this long (s) before the utterance starts or '
                  'after it ends are candidates.',
                  minimum=0.0, maximum=10.0),
    ParameterSpec('use_image_bearing', True,
                  'A track without a valid depth is compared by the bearing of its box '
                  "centre (from the camera's colour CameraInfo); false: such tracks are "
                  'skipped.'),
    ParameterSpec('history_s', 30.0,
                  'Estimates and person tracks are kept this long (s) back from the newest, '
                  'for utterances transcribed late.',
                  minimum=1.0, maximum=600.0),
    AUTOSTART_PARAMETER,
)
