"""The deployment's vocabulary: the robot's name, the people it knows, places, commands.

Given as the `hotwords` parameter and/or a text file (`vocabulary_file`: one name or phrase
per line, `#` starts a comment), read at configure and given to Whisper as the previous
text of its prompt for every utterance, with context or without.

tiny.en, prompted with a list, tends to write the list back ("Kofi, Kofi, Kofi") where it
hears nothing it knows; each entry as a sentence of its own is copied less (`scripts/bench
hotwords`, fan inside the head: requests given a name not said 9 -> 3 of 110, names heard 39
-> 38 of 96), and a transcript that still reads as the copied prompt is decoded again
without it (`copied`).
"""

import re
from pathlib import Path
from typing import List, Sequence


class VocabularyError(ValueError):
    pass


def file_entries(path: Path) -> List[str]:
    """The names and phrases of a vocabulary file, in order."""
    try:
        lines = path.read_text(encoding='utf-8').splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise VocabularyError(f'cannot read {path}: {error}') from None
    entries = (line.split('#', 1)[0].strip() for line in lines)
    return [entry for entry in entries if entry]


def deployment_vocabulary(hotwords: str, vocabulary_file: str) -> List[str]:
    """The entries of `hotwords` (comma-separated) and of the file (when one is named), each
    once, in the order given."""
    entries = [entry.strip() for entry in hotwords.split(',') if entry.strip()]
    if vocabulary_file:
        entries += file_entries(Path(vocabulary_file))
    return list(dict.fromkeys(entries))


def prompt_text(entries: Sequence[str]) -> str:
    """The entries as Whisper's previous text: each a sentence of its own."""
    return ' '.join(entry.rstrip('.') + '.' for entry in entries)


def words(text: str) -> List[str]:
    """Lower-case words, punctuation dropped (a hyphen splits)."""
    return re.sub(r"[^a-z0-9' ]+", ' ', text.lower().replace('-', ' ')).split()


def times_written(entry: str, text: str) -> int:
    """How often `entry`'s words stand in `text` side by side, in order."""
    return _occurrences(words(entry), words(text))


def copied(text: str, entries: Sequence[str]) -> bool:
    """Whether a transcript reads as the prompt written back rather than as speech: an entry
    written twice, or two of its sentences each nothing but an entry."""
    text_words = words(text)
    entry_words = [words(entry) for entry in entries]
    if any(_occurrences(entry, text_words) > 1 for entry in entry_words):
        return True
    bare = {tuple(entry) for entry in entry_words}
    sentences = (tuple(words(sentence)) for sentence in re.split(r'[.?!]', text))
    return sum(sentence in bare for sentence in sentences) >= 2


def _occurrences(entry_words: List[str], text_words: List[str]) -> int:
    size = len(entry_words)
    return sum(text_words[k:k + size] == entry_words
               for k in range(len(text_words) - size + 1)) if size else 0
