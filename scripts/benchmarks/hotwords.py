"""What `hotwords` does for the names a deployment expects: the named requests
(dec_bags.audio_scene.named_requests: six requests naming the robot, people and places, in
Pepper's fan noise at 10 dB SNR) as speech_recognition hears them (the array steered at each
request by the node's beamformer (MVDR against the 0.4 s of noise before it), from its true
start - 0.4 s to its end + 0.1 s), through
the node's Whisper call without and with audio_scene.NAMED_REQUEST_HOTWORDS.

    scripts/bench hotwords [--seeds 3]

Prints one JSON line: WER and the share of the names heard, each way, on the same audio.
"""

import argparse
import json
import os
import re

import numpy as np

from dec_bags import audio_scene
from dec_bags.word_error_rate import word_error_rate
from speech_event.core.beamformer import ArrayBeamformer, ArrayRecorder
from speech_event.core.segment_transcriber import Context, WhisperTranscriber
from speech_event.core.silero_vad import SAMPLE_RATE

MODEL = audio_scene.WORKSPACE / 'speech_event' / 'models' / 'faster-whisper-tiny.en'
LEAD_S, TAIL_S = 0.4, 0.1


def heard_requests(seed: int):
    """[(reference, beamformed audio)] of one noise draw."""
    audio, truth = audio_scene.synthesize(audio_scene.named_requests(), seed)
    pcm = (np.clip(np.rint(audio * 32767.0), -32768, 32767) / 32768.0).astype(np.float32)
    recorder = ArrayRecorder(len(pcm), audio_scene.FS, SAMPLE_RATE, truth['duration_s'] + 1)
    for start in range(0, pcm.shape[1], audio_scene.CHUNK_SAMPLES):
        recorder.push(pcm[:, start:start + audio_scene.CHUNK_SAMPLES])
    beamformer = ArrayBeamformer(audio_scene.microphone_positions(), SAMPLE_RATE, mvdr=True)
    return [(s['text'], beamformer(recorder.span(round((s['start_s'] - LEAD_S) * SAMPLE_RATE),
                                                 round((s['end_s'] + TAIL_S) * SAMPLE_RATE)),
                                   round(LEAD_S * SAMPLE_RATE)).audio)
            for s in truth['segments']]


def words(text: str):
    return re.findall(r"[a-z']+", text.lower())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', type=int, default=3, help='noise draws')
    args = parser.parse_args()
    names = set(words(audio_scene.NAMED_REQUEST_HOTWORDS))
    requests = [r for seed in range(args.seeds) for r in heard_requests(seed)]
    references = [text for text, _ in requests]
    report = {'benchmark': 'hotwords', 'requests': len(requests),
              'hotwords': audio_scene.NAMED_REQUEST_HOTWORDS,
              'kernel': os.environ.get('CT2_FORCE_CPU_ISA', 'default')}
    per_seed = len(requests) // args.seeds
    for label, hotwords, with_context in (
            ('without', '', False), ('with', audio_scene.NAMED_REQUEST_HOTWORDS, False),
            ('context_without', '', True),
            ('context_with', audio_scene.NAMED_REQUEST_HOTWORDS, True)):
        whisper = WhisperTranscriber(str(MODEL), 'cpu', 'int8', 'en', True, hotwords=hotwords)
        hypotheses = []
        for index, (_, audio) in enumerate(requests):
            # the first request of each noise draw has none before it
            context = (Context(requests[index - 1][1], hypotheses[-1], 0)
                       if with_context and index % per_seed else None)
            hypotheses.append(whisper(audio, context))
        said = [w for text in references for w in words(text) if w in names]
        heard = sum(min(words(h).count(name), words(r).count(name))
                    for r, h in zip(references, hypotheses) for name in names)
        report[label] = {'wer': round(word_error_rate([' '.join(references)],
                                                      [' '.join(hypotheses)]), 3),
                         'names_heard': f'{heard}/{len(said)}',
                         'transcripts': hypotheses[:per_seed]}
    print(json.dumps(report))


if __name__ == '__main__':
    main()
