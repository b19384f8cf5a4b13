"""The deployment vocabulary: hotwords and a vocabulary file made one hint for Whisper (each
entry a sentence of its own), a transcript that copies the hint told from one that names an
entry, and a vocabulary too long for Whisper's prompt refused at start-up."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.signal import resample_poly

from conftest import WORKSPACE
from dec_bags import audio_scene
from dec_common.core.startup_error import StartupError
from speech_event.core import speech_recognition_setup as setup
from speech_event.core.segment_transcriber import WhisperTranscriber
from speech_event.core.vocabulary import (VocabularyError, copied, deployment_vocabulary,
                                          prompt_text)

WHISPER_TINY = WORKSPACE / 'speech_event' / 'models' / 'faster-whisper-tiny.en'


def test_the_file_adds_its_entries_after_the_hotwords_each_once(tmp_path):
    names = tmp_path / 'names.txt'
    names.write_text('# the people the robot knows\nAmina\nKwame Mensah   # the director\n\n'
                     'Kigali\nPepper\n', encoding='utf-8')
    assert deployment_vocabulary('Pepper, Kigali, follow me', str(names)) == \
        ['Pepper', 'Kigali', 'follow me', 'Amina', 'Kwame Mensah']
    assert deployment_vocabulary('Pepper', '') == ['Pepper']
    assert deployment_vocabulary('', '') == []


def test_the_hint_gives_each_entry_a_sentence_of_its_own():
    assert prompt_text(['Pepper', 'Kwame Mensah', 'follow me.']) == \
        'Pepper. Kwame Mensah. follow me.'
    assert prompt_text([]) == ''


ENTRIES = ['Pepper', 'Kofi', 'Tsegaye', 'Fatoumata', 'Addis Ababa', 'Nyerere room']


@pytest.mark.parametrize('transcript', [
    # tiny.en's own copies of the hint, from scripts/bench hotwords
    'Tornle. Fatoumata. Kofi. Kofi. Kofi.', 'Kofi. Tsegaye.', 'Tsegaye, Tsegaye, Tsegaye,',
    'Harare, Nyerere room, Nyerere room'])
def test_a_transcript_that_writes_the_hint_back_is_a_copy(transcript):
    assert copied(transcript, ENTRIES)


@pytest.mark.parametrize('transcript', [
    'Kofi.', 'Tell Kofi that the taxi is waiting.', 'Pepper, please take Kofi to Addis Ababa.',
    'My name is Fatoumata. I come from Addis Ababa.', 'Coffee, coffee, coffee.', ''])
def test_a_transcript_that_names_entries_is_not_a_copy(transcript):
    assert not copied(transcript, ENTRIES)


def test_a_missing_or_unreadable_file_is_named(tmp_path):
    with pytest.raises(VocabularyError, match='names.txt'):
        deployment_vocabulary('', str(tmp_path / 'names.txt'))
    binary = tmp_path / 'binary.txt'
    binary.write_bytes(b'\xff\xfe\x00\x80')
    with pytest.raises(VocabularyError, match='binary.txt'):
        deployment_vocabulary('', str(binary))


def test_a_vocabulary_longer_than_half_the_prompt_is_counted():
    short = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True,
                               prompt_text='Pepper. Amina. Kigali.')
    assert short.prompt_overflow == 0
    many = prompt_text([f'Name{k}' for k in range(200)])
    long = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True,
                              prompt_text=many)
    assert long.prompt_overflow > 0 and long.max_prompt_tokens == 223


def test_start_up_refuses_a_vocabulary_too_long_for_the_prompt(monkeypatch):
    monkeypatch.setattr(setup, 'share_directory', lambda: WORKSPACE / 'speech_event')
    config = SimpleNamespace(whisper_model_id='faster-whisper-tiny.en', device='cpu',
                             compute_type='int8', language='en', whisper_window_s=20.0,
                             hotwords=', '.join(f'Name{k}' for k in range(200)),
                             vocabulary_file='')
    with pytest.raises(StartupError, match="'hotwords', 'vocabulary_file'"):
        setup.load_whisper(config)


def test_a_copied_transcript_is_decoded_again_without_the_hint():
    """A name said three times reads as a copy: the text is then the one without the hint
    (the same prompt, so the same decoding as a transcriber without a vocabulary)."""
    speech = resample_poly(audio_scene.speak('kofi kofi kofi'), 1, 3).astype(np.float32) * 0.3
    entries = ['Kofi', 'Amina']
    hinted = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True,
                                prompt_text=prompt_text(entries), vocabulary=entries)
    plain = WhisperTranscriber(str(WHISPER_TINY), 'cpu', 'int8', 'en', local_files_only=True)
    assert hinted(speech) == plain(speech)
    assert hinted.copies_decoded_again == 1
