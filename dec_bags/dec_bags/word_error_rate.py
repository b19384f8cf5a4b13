"""Word error rate of transcripts against the ground truth sentences.

Words are compared after normalisation (lower case, punctuation dropped, hyphens split), so
"Hello, robot." matches "hello robot": ASR output differs from the reference in ways no one
cares about, and exact-string tests of ASR are brittle.
"""

from typing import Iterable, Sequence

# the node's own normalisation (it tells a vocabulary entry in a transcript), so that the
# benchmarks count words as the node does
from speech_event.core.vocabulary import words  # noqa: F401 (re-exported)


def word_errors(reference: Sequence[str], hypothesis: Sequence[str]) -> int:
    """Substitutions + deletions + insertions (Levenshtein distance over words)."""
    previous = list(range(len(hypothesis) + 1))
    for i, ref_word in enumerate(reference, start=1):
        current = [i]
        for j, hyp_word in enumerate(hypothesis, start=1):
            current.append(min(previous[j] + 1, current[j - 1] + 1,
                               previous[j - 1] + (ref_word != hyp_word)))
        previous = current
    return previous[-1]


def word_error_rate(references: Iterable[str], hypotheses: Iterable[str]) -> float:
    """Corpus WER: all errors over all reference words, the pairs taken in order."""
    errors = total = 0
    for reference, hypothesis in zip(references, hypotheses, strict=True):
        ref_words = words(reference)
        errors += word_errors(ref_words, words(hypothesis))
        total += len(ref_words)
    if total == 0:
        raise ValueError('word error rate of an empty reference')
    return errors / total
