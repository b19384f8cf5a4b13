"""The stream as Silero VAD's 32 ms chunks: resampled as a whole, however it is cut into
blocks, the remainder carried over, and started afresh by reset."""

import numpy as np
from scipy.signal import resample_poly

from speech_event.core.silero_vad import CHUNK_SAMPLES
from speech_event.core.vad_chunks import VadChunks


def test_blocks_of_any_size_give_the_chunks_of_the_whole_stream():
    stream = np.random.default_rng(0).standard_normal(48000).astype(np.float32)
    whole = VadChunks(48000).push(stream)
    chunker = VadChunks(48000)
    cut = [chunk for start in range(0, len(stream), 4096)
           for chunk in chunker.push(stream[start:start + 4096])]
    assert len(cut) == len(whole) > 0 and all(len(chunk) == CHUNK_SAMPLES for chunk in cut)
    np.testing.assert_allclose(np.concatenate(cut), np.concatenate(whole), atol=1e-6)
    resampled = resample_poly(stream.astype(np.float64), 1, 3)
    np.testing.assert_allclose(np.concatenate(whole), resampled[:len(whole) * CHUNK_SAMPLES],
                               atol=1e-5)


def test_reset_drops_what_was_carried_over():
    chunker = VadChunks(16000)
    assert chunker.push(np.ones(CHUNK_SAMPLES - 1, np.float32)) == []
    chunker.reset()
    assert chunker.push(np.ones(1, np.float32)) == []
    assert len(chunker.push(np.ones(CHUNK_SAMPLES, np.float32))) == 1
