"""Process only the newest items, on a thread of its own.

Receiving callbacks hand items over with `submit` and return at once, so the executor
thread never waits for heavy work. At most `capacity` items wait (1: only the newest); when
a newer one arrives the oldest waiting is dropped (counted), so the output never lags behind
a backlog. A capacity above 1 is for work that itself waits for something that comes later
(face_detection waiting for the frame's person answer), so the frames that arrive meanwhile
are still processed. Where the dropped item carries something the next one must keep,
`combine(dropped, next)` makes the item that replaces the next. An item whose processing
raises is handed with its exception to `on_error` (counted as failed) and the worker goes on
with the next: one odd item must not silently end the node's output.
"""

import threading
from collections import deque
from typing import Any, Callable, Optional


class LatestWorker:

    def __init__(self, process: Callable[[Any], None],
                 on_error: Callable[[Exception], None], name: str = 'latest-worker',
                 combine: Optional[Callable[[Any, Any], Any]] = None, capacity: int = 1):
        if capacity < 1:
            raise ValueError(f'capacity must be at least 1, not {capacity}')
        self._process = process
        self._on_error = on_error
        self._combine = combine
        self._capacity = capacity
        self._condition = threading.Condition()
        self._pending = deque()
        self._stopping = False
        self.submitted = self.processed = self.dropped = self.failed = 0
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, item: Any) -> None:
        with self._condition:
            self._pending.append(item)
            if len(self._pending) > self._capacity:
                self.dropped += 1
                dropped = self._pending.popleft()
                if self._combine is not None:
                    self._pending[0] = self._combine(dropped, self._pending[0])
            self.submitted += 1
            self._condition.notify()

    def _run(self) -> None:
        while True:
            with self._condition:
                while not self._pending and not self._stopping:
                    self._condition.wait()
                if self._stopping:
                    return
                item = self._pending.popleft()
            try:
                self._process(item)
            except Exception as error:  # noqa: BLE001 - reported, and the next item goes on
                with self._condition:
                    self.failed += 1
                self._on_error(error)
                continue
            with self._condition:
                self.processed += 1

    def stop(self, timeout: float = 5.0) -> None:
        with self._condition:
            self._stopping = True
            self._condition.notify()
        self._thread.join(timeout)
