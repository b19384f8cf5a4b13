"""Start-up of the speech_recognition node: configuration checks and model loading.

Everything here fails with a StartupError that names the parameter or file at fault and
says how to fix it, before the node subscribes to anything.
"""

import os
from pathlib import Path

from ament_index_python.packages import get_package_share_directory

from dec_common.core.startup_error import StartupError
from speech_event.core.beamformer import ArrayBeamformer
from speech_event.core.microphone_array import GeometryError, load_pepper_microphone_array
from speech_event.core.noise_covariance import NoiseCovariance, NoiseRecordingError
from speech_event.core.noise_profile import NoiseProfileError, load_noise_profile
from speech_event.core.segment_transcriber import UnsupportedLanguage, WhisperTranscriber
from speech_event.core.silero_vad import SAMPLE_RATE, SileroVad
from speech_event.core.speech_event_denoiser import SpeechDenoiser
from speech_event.core.speech_segmenter import SegmenterConfig
from speech_event.core.vocabulary import VocabularyError, deployment_vocabulary, prompt_text

PACKAGE = 'speech_event'
VAD_MODEL = 'silero_vad_v6.onnx'
PROVISION = '.venv/bin/python scripts/models/provision.py --only'
HOW_TO_GET_VAD = f'run scripts/setup.sh (or {PROVISION} speech_event_silero_vad), then rebuild'
HOW_TO_GET_WHISPER = (f'run scripts/setup.sh (or {PROVISION} speech_event_whisper_tiny_en) for '
                      'the bundled faster-whisper-tiny.en, or give a CTranslate2 directory or '
                      'a Hugging Face model id')


def share_directory() -> Path:
    return Path(get_package_share_directory(PACKAGE))


def check_configuration(config) -> None:
    """Checks across parameters, which the per-parameter ranges cannot make."""
    if config.neg_threshold > config.speech_threshold:
        raise StartupError(
            f"parameter 'neg_threshold' = {config.neg_threshold} is above 'speech_threshold' "
            f'= {config.speech_threshold}; the silence threshold must not exceed the speech one')
    if config.min_speech_duration >= config.max_speech_duration_s:
        raise StartupError(
            f"parameter 'min_speech_duration' = {config.min_speech_duration} s is not below "
            f"'max_speech_duration_s' = {config.max_speech_duration_s} s: no segment could be kept")


def segmenter_config(config) -> SegmenterConfig:
    return SegmenterConfig(
        sample_rate=config.sample_rate, speech_threshold=config.speech_threshold,
        neg_threshold=config.neg_threshold, min_silence_ms=config.min_silence_duration_ms,
        min_speech_s=config.min_speech_duration, max_speech_s=config.max_speech_duration_s,
        pre_speech_ms=config.pre_speech_buffer_ms, onset_lookback_ms=config.onset_lookback_ms)


def load_beamformer(config):
    """The array's channel ids and its beamformer; ((), None) for beamformer 'channel'."""
    if config.beamformer == 'channel':
        return (), None
    try:
        array = load_pepper_microphone_array()
    except GeometryError as error:
        raise StartupError(f'{error}; reinstall the speech_event package') from None
    if config.channel not in array.channels:
        raise StartupError(
            f"parameter 'channel' = {config.channel} is not one of the array's microphones "
            f"{list(array.channels)} (data/pepper_microphones.yaml), which beamformer "
            f"'{config.beamformer}' needs as its reference; choose one, or beamformer 'channel'")
    beamformer = ArrayBeamformer(array.positions, config.sample_rate,
                                 mvdr=config.beamformer == 'mvdr',
                                 time_constant_s=config.array_noise_time_constant_s)
    if beamformer.noise is not None and config.array_noise_recording:
        seed_noise(beamformer.noise, config.array_noise_recording)
    return array.channels, beamformer


def seed_noise(covariance: NoiseCovariance, recording: str) -> None:
    """The learned noise seeded from `array_noise_recording`."""
    path = Path(recording)
    if not path.is_absolute():
        path = share_directory() / path
    try:
        covariance.seed_from_wav(path)
    except NoiseRecordingError as error:
        raise StartupError(f"parameter 'array_noise_recording': {error}; record the robot "
                           'alone with audio_recorder (README: the robot\'s noise)') from None


def load_vad() -> SileroVad:
    path = share_directory() / 'models' / VAD_MODEL
    if not path.is_file():
        raise StartupError(f'VAD model not found at {path}; {HOW_TO_GET_VAD}')
    try:
        return SileroVad(path)
    except Exception as error:  # noqa: BLE001 - onnxruntime raises several kinds
        raise StartupError(f'VAD model {path} cannot be loaded: {error}; {HOW_TO_GET_VAD}') \
            from None


def load_whisper(config) -> WhisperTranscriber:
    """The model named by whisper_model_id: an absolute directory, a name in the installed
    models/ folder, or (when neither exists) a Hugging Face model id."""
    name = config.whisper_model_id
    path = Path(name) if Path(name).is_absolute() else share_directory() / 'models' / name
    is_hub_id = not Path(name).is_absolute() and name.count('/') == 1 and not path.exists()
    if not path.is_dir() and not is_hub_id:
        raise StartupError(f"parameter 'whisper_model_id': model '{name}' not found at {path}; "
                           f'{HOW_TO_GET_WHISPER}')
    offline = os.environ.get('HF_HUB_OFFLINE', '') not in ('', '0')
    try:
        vocabulary = deployment_vocabulary(config.hotwords, config.vocabulary_file)
    except VocabularyError as error:
        raise StartupError(f"parameter 'vocabulary_file': {error}") from None
    try:
        whisper = WhisperTranscriber(name if is_hub_id else str(path), config.device,
                                     config.compute_type, config.language,
                                     local_files_only=offline or not is_hub_id,
                                     prompt_text=prompt_text(vocabulary), vocabulary=vocabulary,
                                     window_s=config.whisper_window_s)
    except UnsupportedLanguage as error:
        raise StartupError(f"parameter 'language' = {config.language!r}: {error}") from None
    except Exception as error:  # noqa: BLE001 - CTranslate2 and the hub raise many kinds
        if is_hub_id:
            where = ('the hub is not reachable (HF_HUB_OFFLINE is set) and it is not in the '
                     'local cache' if offline else 'it could not be downloaded or loaded')
            raise StartupError(f"parameter 'whisper_model_id': '{name}' is not a local model "
                               f'(looked at {path}) and {where}: {error}; '
                               f'{HOW_TO_GET_WHISPER}') from None
        raise StartupError(f"parameters 'whisper_model_id', 'device', 'compute_type': "
                           f'faster-whisper cannot load {path} as '
                           f'{config.device}/{config.compute_type}: {error}') from None
    if whisper.prompt_overflow:
        raise StartupError(
            f"parameters 'hotwords', 'vocabulary_file': the vocabulary is "
            f'{whisper.prompt_overflow} tokens longer than the half of Whisper\'s prompt it '
            f'may take ({whisper.max_prompt_tokens} tokens); leave out the names least needed')
    return whisper


def load_denoiser(config) -> SpeechDenoiser:
    path = Path(config.noise_profile_path)
    if not path.is_absolute():
        path = share_directory() / path
    try:
        profile = load_noise_profile(path, SAMPLE_RATE)
    except NoiseProfileError as error:
        raise StartupError(f"parameter 'noise_profile_path': {error}") from None
    return SpeechDenoiser(profile, config.noise_alpha)
