"""Judging speaker matching against a generated scene's truth (the two_speakers scenarios):
which truth segment an utterance is, and which actor a person track is."""

from typing import Sequence

from dec_common.core.stamps import stamp_ns
from dec_common.core.tracked_objects import tracked_objects


def seconds(stamp, truth: dict) -> float:
    """A message stamp as seconds since the bag's start."""
    return (stamp_ns(stamp) - truth['start_ns']) / 1e9


def truth_segment(start, end, truth: dict) -> dict:
    """The truth's audio segment that the span [start, end] (stamps) overlaps most; a
    ValueError when it overlaps none."""
    start_s, end_s = seconds(start, truth), seconds(end, truth)
    segments = truth['audio']['segments']
    overlaps = [min(end_s, s['end_s']) - max(start_s, s['start_s']) for s in segments]
    best = max(range(len(segments)), key=overlaps.__getitem__)
    if overlaps[best] <= 0:
        raise ValueError(f'{start_s:.2f}-{end_s:.2f} s overlaps no speech of the truth')
    return segments[best]


def actor_of_track(label: str, person_messages: Sequence, truth: dict) -> str:
    """The actor standing where track `label` is: whose box centre column is nearest the
    track's mean box centre over the PersonDetection messages that have it (the actors stand
    still); a ValueError when none has."""
    tracks = [tracked_objects(m) for m in person_messages]
    columns = [t.centres[t.ids.index(label), 0] for t in tracks if label in t.ids]
    if not columns:
        raise ValueError(f'track {label} is in no person message')
    column = sum(columns) / len(columns)
    people = truth['video']['frames'][0]['people']
    return min(people, key=lambda person: abs((person['box'][0] + person['box'][2] - 1) / 2
                                              - column))['id']
