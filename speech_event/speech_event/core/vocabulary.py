"""The deployment's vocabulary: the robot's name, the people it knows, places, commands.

Given as the `hotwords` parameter and/or a text file (`vocabulary_file`: one name or phrase
per line, `#` starts a comment), read at configure and given to Whisper as the hint in its
prompt for every utterance.
"""

from pathlib import Path
from typing import List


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


def deployment_vocabulary(hotwords: str, vocabulary_file: str) -> str:
    """`hotwords` and the file's entries (when a file is named) as one comma-separated hint,
    each entry once, in the order given."""
    entries = [entry.strip() for entry in hotwords.split(',') if entry.strip()]
    if vocabulary_file:
        entries += file_entries(Path(vocabulary_file))
    unique = list(dict.fromkeys(entries))
    return ', '.join(unique)
