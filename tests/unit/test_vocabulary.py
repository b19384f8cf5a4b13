"""The deployment vocabulary: hotwords and a vocabulary file made one hint for Whisper, and
a vocabulary too long for Whisper's prompt refused at start-up."""

from types import SimpleNamespace

import pytest

from conftest import WORKSPACE
from dec_common.core.startup_error import StartupError
from speech_event.core import speech_recognition_setup as setup
from speech_event.core.segment_transcriber import WhisperTranscriber
from speech_event.core.vocabulary import VocabularyError, deployment_vocabulary

WHISPER_TINY = WORKSPACE / 'speech_event' / 'models' / 'faster-whisper-tiny.en'


def test_the_file_adds_its_entries_after_the_hotwords_each_once(tmp_path):
    names = tmp_path / 'names.txt'
    names.write_text('# the people the robot knows\nAmina\nKwame Mensah   # the director\n\n'
                     'Kigali\nPepper\n', encoding='utf-8')
    assert deployment_vocabulary('Pepper, Kigali, follow me', str(names)) == \
        'Pepper, Kigali, follow me, Amina, Kwame Mensah'
    assert deployment_vocabulary('Pepper', '') == 'Pepper'
    assert deployment_vocabulary('', '') == ''


def test_a_missing_or_unreadable_file_is_named(tmp_path):
    with pytest.raises(VocabularyError, match='names.txt'):
        deployment_vocabulary('', str(tmp_path / 'names.txt'))
    binary = tmp_path / 'binary.txt'
    binary.write_bytes(b'\xff\xfe\x00\x80')
    with pytest.raises(VocabularyError, match='binary.txt'):
        deployment_vocabulary('', str(binary))


def test_a_vocabulary_longer_than_half_the_prompt_is_counted():
    short = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True,
                               hotwords='Pepper, Amina, Kigali')
    assert short.hotword_overflow == 0
    many = ', '.join(f'Name{k}' for k in range(200))
    long = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True,
                              hotwords=many)
    assert long.hotword_overflow > 0 and long.max_hotword_tokens == 223


def test_start_up_refuses_a_vocabulary_too_long_for_the_prompt(monkeypatch):
    monkeypatch.setattr(setup, 'share_directory', lambda: WORKSPACE / 'speech_event')
    config = SimpleNamespace(whisper_model_id='faster-whisper-tiny.en', device='cpu',
                             compute_type='int8', language='en', whisper_window_s=20.0,
                             hotwords=', '.join(f'Name{k}' for k in range(200)),
                             vocabulary_file='')
    with pytest.raises(StartupError, match="'hotwords', 'vocabulary_file'"):
        setup.load_whisper(config)
