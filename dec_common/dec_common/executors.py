"""rclpy's executors, surviving an entity destroyed on another thread while they build their
wait set.

rclpy (Humble to Kilted) lists a node's waitables (the QoS event handlers of its publishers
and subscriptions among them), then marks each in use; one whose destruction was requested
in between is skipped when marked but still added to the wait set, which raises InvalidHandle
out of spin_once and ends the spin. A lifecycle deactivation destroys publishers and
subscriptions from a callback while a MultiThreadedExecutor's spin thread builds the next wait
set; a test destroys them from its own thread under a background spin (seen: a test process
that went deaf for the rest of its file). The next wait set is built without the destroyed
entity, so the wait is simply built again.
"""

from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy


class _RebuildsWaitSet:
    def wait_for_ready_callbacks(self, *args, **kwargs):
        while True:
            try:
                return super().wait_for_ready_callbacks(*args, **kwargs)
            except _rclpy.InvalidHandle:
                continue


class SingleThreadedSpinner(_RebuildsWaitSet, SingleThreadedExecutor):
    """SingleThreadedExecutor, surviving entities destroyed on other threads."""


class MultiThreadedSpinner(_RebuildsWaitSet, MultiThreadedExecutor):
    """MultiThreadedExecutor, surviving entities destroyed by its own callbacks or others."""

    def finish_callbacks(self) -> None:
        """Run the callbacks still queued in the threads to their end; call it once nothing
        spins the executor any more, before `shutdown`. rclpy (Humble to Kilted) destroys the
        guard condition before it waits for its threads, and a callback task still queued
        then fails on the guard's first trigger, its exception printed at exit ("The
        following exception was never retrieved: cannot use Destroyable because destruction
        was requested", seen at Ctrl-C of speech_recognition)."""
        self._executor.shutdown(wait=True)
