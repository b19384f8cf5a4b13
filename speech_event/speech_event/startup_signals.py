"""Hold Ctrl-C and SIGTERM while a node loads its models; honour them once it runs.

Model loading (CTranslate2, ONNX Runtime) cannot be interrupted cleanly halfway, and takes
about a second: a stop requested meanwhile would otherwise end the process from inside the
loader (exit 130 or -15). Held instead, the signal is sent again from the node's first
executor callback, when the runner's own handlers are installed, and the node shuts down
cleanly (exit 0) as it would after any stop request.
"""

import signal
import threading
from typing import Dict, Optional

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopSignalsHeld:

    def __init__(self):
        self.received: Optional[int] = None
        self._previous: Dict[int, object] = {}

    def __enter__(self):
        # Only the main thread may set handlers; elsewhere (a node built by a test harness)
        # there is nothing to hold.
        if threading.current_thread() is threading.main_thread():
            for signum in STOP_SIGNALS:
                self._previous[signum] = signal.signal(signum, self._hold)
        return self

    def __exit__(self, *_exc) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)

    def resend(self) -> None:
        """Deliver the held signal (call once the node spins)."""
        if self.received is not None:
            signal.raise_signal(self.received)
            self.received = None

    def _hold(self, signum, _frame) -> None:
        self.received = self.received or signum
