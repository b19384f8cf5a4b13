"""Silero VAD v6 (ONNX) run on a stream, one 512-sample chunk of 16 kHz audio at a time.

The model is recurrent: each call takes the chunk with the 64 samples before it as context,
and the LSTM state (h, c) that the previous call returned; both carry across chunks, so the
probabilities of a stream fed chunk by chunk are those of the whole recording.
"""

from pathlib import Path

import numpy as np

from dec_common.core.onnx_sessions import open_session

SAMPLE_RATE = 16000
CHUNK_SAMPLES = 512       # 32 ms, the chunk the v6 model takes at 16 kHz
CONTEXT_SAMPLES = 64
_STATE_SHAPE = (1, 1, 128)


class SileroVad:

    def __init__(self, model_path: Path):
        # One chunk is a few hundred thousand FLOPs: threads (or a GPU) would cost more than
        # they save, and the cores are better left to Whisper.
        self._session = open_session(model_path, threads=1, device='cpu')
        inputs = {i.name: i.shape for i in self._session.get_inputs()}
        if inputs.get('input') != ['seq_len', CONTEXT_SAMPLES + CHUNK_SAMPLES] or 'h' not in inputs:
            raise ValueError(f'{model_path} is not a Silero VAD v6 model (inputs {inputs}, '
                             f"expected input [seq_len, {CONTEXT_SAMPLES + CHUNK_SAMPLES}], h, c)")
        self.reset()

    def reset(self) -> None:
        """Forget the stream: the next chunk starts a new one."""
        self._h = np.zeros(_STATE_SHAPE, np.float32)
        self._c = np.zeros(_STATE_SHAPE, np.float32)
        self._context = np.zeros(CONTEXT_SAMPLES, np.float32)

    def probability(self, chunk: np.ndarray) -> float:
        """The probability that `chunk` (CHUNK_SAMPLES floats, full scale 1.0) is speech."""
        chunk = np.asarray(chunk, np.float32)
        window = np.concatenate([self._context, chunk])[np.newaxis]
        speech, self._h, self._c = self._session.run(
            None, {'input': window, 'h': self._h, 'c': self._c})
        self._context = chunk[-CONTEXT_SAMPLES:]
        return float(speech.ravel()[0])

    def skip(self, chunk: np.ndarray) -> None:
        """Take `chunk` as context without running the model (a chunk the RMS gate let by)."""
        self._context = np.asarray(chunk[-CONTEXT_SAMPLES:], np.float32)
