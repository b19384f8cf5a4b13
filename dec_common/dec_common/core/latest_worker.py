"""Process only the newest item, on a thread of its own.

Receiving callbacks hand items over with `submit` and return at once, so the executor
thread never waits for heavy work; an item not yet started when a newer one arrives is
dropped (counted), so the output never lags behind a backlog; where the dropped item carries
something the newer one must keep, `combine(waiting, newer)` makes the item that replaces
it. An item whose processing
raises is handed with its exception to `on_error` (counted as failed) and the worker goes on
with the next: one odd item must not silently end the node's output.
"""

import threading
from typing import Any, Callable, Optional


class LatestWorker:

    def __init__(self, process: Callable[[Any], None],
                 on_error: Callable[[Exception], None], name: str = 'latest-worker',
                 combine: Optional[Callable[[Any, Any], Any]] = None):
        self._process = process
        self._on_error = on_error
        self._combine = combine
        self._condition = threading.Condition()
        self._pending: Optional[Any] = None
        self._has_pending = False
        self._stopping = False
        self.submitted = self.processed = self.dropped = self.failed = 0
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, item: Any) -> None:
        with self._condition:
            if self._has_pending:
                self.dropped += 1
                if self._combine is not None:
                    item = self._combine(self._pending, item)
            self._pending, self._has_pending = item, True
            self.submitted += 1
            self._condition.notify()

    def _run(self) -> None:
        while True:
            with self._condition:
                while not self._has_pending and not self._stopping:
                    self._condition.wait()
                if self._stopping:
                    return
                item, self._pending, self._has_pending = self._pending, None, False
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
