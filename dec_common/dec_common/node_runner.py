"""Start, spin and stop nodes: the body of every `<pkg>_application.py` (one node) and of
launch_all's in-one-process stack (several nodes, each on an executor thread of its own).

A node's heavy work runs on its own worker threads, so its executor only receives and
dispatches: a SingleThreadedExecutor. A node whose callbacks wait (an action goal waiting
for speech) sets `CONCURRENT_CALLBACKS = True` and gets a MultiThreadedExecutor. Only those:
rclpy's MultiThreadedExecutor re-dispatches callbacks still queued in its thread pool and
then polls without waiting (ros2/rclpy#1452, fixed by #1547 after Humble); measured in
person_detection at 15 fps, its spin thread took 40 % of a core and slowed inference.
"""

import signal
import sys
import threading
import traceback
from typing import Callable, Dict, List, Optional

import rclpy
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from dec_common.core import exit_codes
from dec_common.core.startup_error import StartupError
from dec_common.executors import MultiThreadedSpinner, SingleThreadedSpinner
from dec_common.managed_node import ManagedNode


# How often the spin loop looks at the stop flag; bounds the delay of a SIGTERM shutdown.
_STOP_POLL_S = 0.1


class _StartupInterrupted(BaseException):
    """Ctrl-C or SIGTERM while the node is being built (a BaseException, so that no
    `except Exception` in start-up code swallows it)."""


def run_node(node_factory: Callable[[], Node], args: Optional[List[str]] = None) -> int:
    """Create the node; a managed node (all of the stack's) is then configured and activated
    unless its `autostart` parameter is false (a lifecycle manager does it then). Spin it until
    Ctrl-C or SIGTERM, then shut it down cleanly, a managed node from whichever state it is in.

    A node whose callbacks can run for long (an action goal waiting for speech) may define
    `on_stop_requested()`: it is called when the stop is requested, before the executor
    shuts down (which waits for running callbacks), so that such work can end at once.

    Returns the process exit code (dec_common.core.exit_codes): 0 after a clean shutdown (also
    when stopped while still starting, e.g. loading models), 1 when start-up failed (the
    reason is printed on stderr), 70 when a callback raised at run time (a crash, which the
    launch files restart).
    """
    return run_nodes({'': node_factory}, args)


def run_nodes(node_factories: Dict[str, Callable[[], Node]],
              args: Optional[List[str]] = None) -> int:
    """run_node for several nodes, created in order, each spun on its own executor thread.

    A start-up failure names the node (its key) and destroys the nodes already created.
    """
    # Our own handlers, so that Ctrl-C and SIGTERM both end the spin loop and the nodes are
    # destroyed while their context is still valid.
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop_requested = threading.Event()

    def interrupt_startup(_signum, _frame):
        stop_requested.set()
        raise _StartupInterrupted

    def request_stop(_signum=None, _frame=None):
        stop_requested.set()

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, interrupt_startup)
    nodes: List[Node] = []
    label = ''
    try:
        for label, node_factory in node_factories.items():
            nodes.append(node_factory())
        for label, node in zip(node_factories, nodes):
            if isinstance(node, ManagedNode) and node.autostart:
                node.bring_up()
        # from here a stop request ends the spin loop below
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, request_stop)
    except BaseException as error:  # noqa: BLE001 - every end of start-up gets its exit code
        # a second Ctrl-C (the terminal's and launch's) must not interrupt the clean-up
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, request_stop)
        if stop_requested.is_set():
            # The stop may surface as another error: a system call it interrupted fails in a
            # native library ("initialization failed"), or library code converts the exception.
            print('stopped during start-up', file=sys.stderr, flush=True)
            _destroy_and_shut_down(nodes)
            return exit_codes.STOPPED
        if isinstance(error, StartupError):
            print(f'start-up failed: {_named(label)}{error}', file=sys.stderr, flush=True)
            _destroy_and_shut_down(nodes)
            return exit_codes.STARTUP_FAILED
        print(f'start-up failed: {_named(label)}{type(error).__name__}: {error}',
              file=sys.stderr, flush=True)
        _destroy_and_shut_down(nodes)
        raise

    executors = [_executor_for(node) for node in nodes]
    failures: List[BaseException] = []
    spinners = [threading.Thread(target=_spin, args=(executor, stop_requested, failures),
                                 name=f'spin-{node.get_name()}', daemon=True)
                for node, executor in zip(nodes, executors)]
    for spinner in spinners:
        spinner.start()
    try:
        while rclpy.ok() and not stop_requested.wait(_STOP_POLL_S):
            pass
    finally:
        stop_requested.set()
        for node in nodes:
            node.get_logger().info('shutting down')
            if hasattr(node, 'on_stop_requested'):
                node.on_stop_requested()
        for spinner in spinners:
            spinner.join()
        for executor in executors:
            if isinstance(executor, MultiThreadedSpinner):
                executor.finish_callbacks()
            executor.shutdown()
        _destroy_and_shut_down(nodes)   # each shut down from its state (finalized), destroyed
    if failures:
        # a callback's exception ends the process, as rclpy.spin would, as a crash
        error = failures[0]
        print('crashed: ' + ''.join(traceback.format_exception(
            type(error), error, error.__traceback__)), file=sys.stderr, flush=True)
        return exit_codes.CRASHED
    return exit_codes.STOPPED


def _executor_for(node: Node) -> Executor:
    if getattr(node, 'CONCURRENT_CALLBACKS', False):
        executor: Executor = MultiThreadedSpinner()
    else:
        executor = SingleThreadedSpinner()
    executor.add_node(node)
    return executor


def _spin(executor: Executor, stop_requested: threading.Event,
          failures: List[BaseException]) -> None:
    try:
        while rclpy.ok() and not stop_requested.is_set():
            executor.spin_once(timeout_sec=_STOP_POLL_S)
    except ExternalShutdownException:
        pass
    except BaseException as error:  # noqa: BLE001 - handed to the main thread
        failures.append(error)
    finally:
        stop_requested.set()


def _named(label: str) -> str:
    return f'{label}: ' if label else ''


def _destroy_and_shut_down(nodes: List[Node]) -> None:
    for node in nodes:
        node.destroy_node()
    _shutdown_rclpy()


def _shutdown_rclpy() -> None:
    # Humble has no rclpy helper that shuts down only when still running.
    if rclpy.ok():
        rclpy.shutdown()
