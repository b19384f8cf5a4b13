"""What the deployment vocabulary (`hotwords`, `vocabulary_file`) does for the names a robot
in African contexts must hear: 43 people's names, cities and the robot's rooms from several
countries, each in a request, spoken by two espeak-ng voices (one per noise draw), in Pepper's
fan noise at 10 dB SNR (the fan as per-microphone copies, and as one source inside the head,
audio_scene.FAN_MODELS), heard as speech_recognition hears them (the array steered at each
request by the node's beamformer, MVDR against the 0.4 s of noise before it, from its true
start - 0.4 s to its end + 0.1 s); and 12 requests without any vocabulary word, for false
insertions. Each way through the node's Whisper call: without the vocabulary; the vocabulary
as a comma-separated list (faster-whisper's hotwords); each entry a sentence of its own;
that and a copied prompt decoded again without it (the node's way); the node's way with the
request before as context (its audio and transcript, as the node gives an utterance within
context_window_s of the one before). The real speech of ../shared/data/speech_dev (its
clips, clean) in each way shows whether anything else got worse, and whether an entry is
written where none was said.

    scripts/bench hotwords [--seeds 2] [--fan-models copies in_head none]

Prints one JSON line: per way, names heard (a vocabulary entry said and written, its words in
order), false insertions (a vocabulary entry written in a request that holds none), WER of
the named and the plain requests, the Whisper call's p50 time and the share of calls decoded
twice; speech_dev WER and insertions.
"""

import argparse
import json
import os
import statistics
import time

import numpy as np
from scipy.signal import resample_poly

from dec_bags import audio_scene
from dec_bags.word_error_rate import word_error_rate, words
from speech_event.core.beamformer import ArrayBeamformer, ArrayRecorder
from speech_event.core.segment_transcriber import Context, WhisperTranscriber
from speech_event.core.silero_vad import SAMPLE_RATE
from speech_event.core.vocabulary import prompt_text, times_written

MODEL = audio_scene.WORKSPACE / 'speech_event' / 'models' / 'faster-whisper-tiny.en'
LEAD_S, TAIL_S = 0.4, 0.1
QUIET = 'none'
VOICES = ('en-us', 'en-029')     # espeak-ng's American and Caribbean English
PEOPLE = ('Amina', 'Kwame', 'Chidi', 'Ngozi', 'Abebe', 'Tendai', 'Wanjiru', 'Kofi',
          'Thandiwe', 'Oluwaseun', 'Fatoumata', 'Mwangi', 'Nia', 'Babajide', 'Zanele',
          'Kagiso', 'Mariama', 'Yaw', 'Adaeze', 'Tsegaye', 'Nomvula', 'Ayodele', 'Nkechi',
          'Jabari', 'Makena')
PLACES = ('Kigali', 'Nairobi', 'Accra', 'Lagos', 'Kampala', 'Addis Ababa', 'Dakar', 'Lusaka',
          'Harare', 'Bamako', 'Dodoma', 'Maputo', 'Kumasi', 'Mombasa')
ROOMS = ('Nyerere room', 'Mandela hall', 'Sankara library', 'Lumumba lab')
VOCABULARY = ('Pepper',) + PEOPLE + PLACES + ROOMS
PERSON_REQUESTS = ('please call {}', 'my name is {}', 'is {} here today',
                   'tell {} that the taxi is waiting', 'pepper please find {}')
PLACE_REQUESTS = ('what is the weather in {}', 'i flew in from {} this morning',
                  'how far is {} from here')
ROOM_REQUESTS = ('take me to the {}', 'where is the {}')


def requests():
    """[(text, vocabulary entries said)]: every name in a request, then the plain ones."""
    named = [(PERSON_REQUESTS[k % len(PERSON_REQUESTS)].format(name.lower()), [name])
             for k, name in enumerate(PEOPLE)]
    named += [(PLACE_REQUESTS[k % len(PLACE_REQUESTS)].format(name.lower()), [name])
              for k, name in enumerate(PLACES)]
    named += [(ROOM_REQUESTS[k % len(ROOM_REQUESTS)].format(name.lower()), [name])
              for k, name in enumerate(ROOMS)]
    named = [(text, said + (['Pepper'] if 'pepper' in words(text) else []))
             for text, said in named]
    return named + [(text, []) for text in audio_scene.ASR_SENTENCES]


def heard(texts, seed: int, fan_model: str):
    """The requests as the node's beamformer gives them, one noise draw and voice each."""
    utterances, onset = [], 1.0
    for k, text in enumerate(texts):
        voice = VOICES[(k + seed) % len(VOICES)]
        utterances.append(audio_scene.Utterance(text, onset, (0.0, 30.0, -30.0)[k % 3],
                                                voice=voice))
        onset += len(audio_scene.speak(text, voice)) / audio_scene.FS + 2.0
    noise = {'snr_db': None} if fan_model == QUIET else {'fan_model': fan_model}
    audio, truth = audio_scene.synthesize(
        audio_scene.AudioScenario(round(onset, 1), utterances, **noise), seed)
    pcm = (np.clip(np.rint(audio * 32767.0), -32768, 32767) / 32768.0).astype(np.float32)
    recorder = ArrayRecorder(len(pcm), audio_scene.FS, SAMPLE_RATE, truth['duration_s'] + 1)
    for start in range(0, pcm.shape[1], audio_scene.CHUNK_SAMPLES):
        recorder.push(pcm[:, start:start + audio_scene.CHUNK_SAMPLES])
    beamformer = ArrayBeamformer(audio_scene.microphone_positions(), SAMPLE_RATE, mvdr=True)
    return [beamformer(recorder.span(round((s['start_s'] - LEAD_S) * SAMPLE_RATE),
                                     round((s['end_s'] + TAIL_S) * SAMPLE_RATE)),
                       round(LEAD_S * SAMPLE_RATE)).audio for s in truth['segments']]


def written(entry: str, text: str) -> bool:
    return times_written(entry, text) > 0


def speech_dev_clips():
    transcripts = audio_scene.recorded_transcripts()
    return [(text, resample_poly(audio_scene.recorded(name), SAMPLE_RATE, audio_scene.FS)
             .astype(np.float32)) for name, text in sorted(transcripts.items())]


def measure(whisper, heard_requests, with_context: bool, per_draw: int) -> dict:
    hypotheses, times, decoded_twice = [], [], whisper.copies_decoded_again
    for index, (text, said, audio) in enumerate(heard_requests):
        context = (Context(heard_requests[index - 1][2], hypotheses[-1], 0)
                   if with_context and index % per_draw else None)
        started = time.perf_counter()
        hypotheses.append(whisper(audio, context))
        times.append(time.perf_counter() - started)
    named = [(r, h) for r, h in zip(heard_requests, hypotheses) if r[1]]
    plain = [(r, h) for r, h in zip(heard_requests, hypotheses) if not r[1]]
    said = sum(len(r[1]) for r, _ in named)
    caught = sum(written(entry, h) for r, h in named for entry in r[1])
    wrong = [(r, h) for r, h in zip(heard_requests, hypotheses)
             if any(written(entry, h) and not written(entry, r[0]) for entry in VOCABULARY)]
    inserted = [h for _, h in wrong]
    return {
        'names_heard': f'{caught}/{said}', 'names_heard_share': round(caught / said, 3),
        'false_insertions': f'{sum(1 for r, _ in wrong if not r[1])}/{len(plain)}',
        'requests_with_a_wrong_name': len(wrong),
        'wer_named': round(word_error_rate([r[0] for r, _ in named], [h for _, h in named]), 3),
        'wer_plain': round(word_error_rate([r[0] for r, _ in plain], [h for _, h in plain]), 3),
        'whisper_p50_s': round(statistics.median(times), 3),
        'decoded_twice': f'{whisper.copies_decoded_again - decoded_twice}/{len(times)}',
        'missed_examples': [h for r, h in named if not all(written(e, h) for e in r[1])][:8],
        'inserted_examples': inserted[:5],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', type=int, default=2, help='noise draws (and voices)')
    parser.add_argument('--fan-models', nargs='+', default=['copies', 'in_head'],
                        choices=audio_scene.FAN_MODELS + (QUIET,),
                        help=f'{QUIET}: no fan at all, what the voices themselves allow')
    args = parser.parse_args()
    texts = requests()
    clips = speech_dev_clips()
    report = {'benchmark': 'hotwords', 'requests': len(texts) * args.seeds,
              'vocabulary_entries': len(VOCABULARY), 'voices': VOICES, 'seeds': args.seeds,
              'kernel': os.environ.get('CT2_FORCE_CPU_ISA', 'default')}
    entries = list(VOCABULARY)
    # (label, previous text, entries told apart from a copy, with context)
    ways = (('without', '', (), False), ('as_list', ', '.join(entries), (), False),
            ('as_sentences', prompt_text(entries), (), False),
            ('node', prompt_text(entries), entries, False),
            ('node_with_context', prompt_text(entries), entries, True))
    whispers = {label: WhisperTranscriber(str(MODEL), 'cpu', 'int8', 'en', True,
                                          prompt_text=text, vocabulary=told)
                for label, text, told, _ in ways}
    for label, _, _, with_context in ways:
        if not with_context:
            hypotheses = [whispers[label](audio) for _, audio in clips]
            report[f'speech_dev_{label}'] = {
                'wer': round(word_error_rate([text for text, _ in clips], hypotheses), 3),
                'insertions': f'{sum(any(written(e, h) for e in VOCABULARY) for h in hypotheses)}'
                              f'/{len(clips)}'}
    for fan_model in args.fan_models:
        heard_requests = [
            (text, said, audio) for seed in range(args.seeds)
            for (text, said), audio in zip(texts, heard([t for t, _ in texts], seed, fan_model))]
        report[fan_model] = {label: measure(whispers[label], heard_requests, with_context,
                                            len(texts)) for label, _, _, with_context in ways}
    print(json.dumps(report))


if __name__ == '__main__':
    main()
