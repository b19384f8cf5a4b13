"""Every node of the stack is a ROS 2 managed (lifecycle) node: `ros2 lifecycle set <node>
configure | activate | deactivate | cleanup | shutdown`, with the states meaning:

- unconfigured: the lifecycle services, /diagnostics and the `autostart` parameter only;
- configure: the node's parameters declared, read and validated, its models loaded and warmed
  up; a bad value or a missing model fails the transition with the message that a start-up
  failure prints (logged, and on /diagnostics), and the node stays unconfigured;
- activate: its publishers, subscriptions, timers and worker threads start;
- deactivate: they are destroyed and stopped again (no topic of its own but /diagnostics, next
  to no CPU), the models kept, so activate again takes milliseconds;
- cleanup: back to unconfigured, models and files released; shutdown: from any state, the
  same, then finalized.

A node writes `configure()` (raising StartupError for a bad configuration) and `activate()`.
What they create and must undo is registered as they go (`release_on_cleanup`,
`release_on_deactivate`, or the create_active_* helpers), and undone in reverse order at
cleanup and deactivate, also when a transition fails half-way. With `autostart` (the default)
the runner configures and activates the node at start-up, as a plain node starts.
"""

import traceback
from contextlib import ExitStack
from types import SimpleNamespace
from typing import Callable, Iterable, Optional

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from dec_common.core.lifecycle_parameters import AUTOSTART_PARAMETER
from dec_common.core.parameter_spec import ParameterSpec
from dec_common.core.startup_error import StartupError
from dec_common.core.silent_inputs import WatchedInput
from dec_common.diagnostics import ERROR, OK, DiagnosticsPublisher, Report
from dec_common.input_watch import InputWatch, type_name
from dec_common.parameters import LiveApply, declare_parameters, watch_live_parameters

UNCONFIGURED, INACTIVE, ACTIVE, FINALIZED = 'unconfigured', 'inactive', 'active', 'finalized'
SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


class ManagedNode(LifecycleNode):

    # how often /diagnostics reports the node (its state, and its health while active)
    DIAGNOSTICS_PERIOD_S = 1.0
    # how long a watched input may stay silent before the console says so
    SILENT_INPUT_S = 5.0
    # None until __init__ has set it: a Ctrl-C inside rclpy's constructor leaves the node half
    # built, and rclpy's shutdown still destroys it
    lifecycle_state: Optional[str] = None

    def __init__(self, node_name: str, **kwargs):
        super().__init__(node_name, **kwargs)
        self.autostart = declare_parameters(self, (AUTOSTART_PARAMETER,)).autostart
        self.lifecycle_state = UNCONFIGURED
        self.configure_failure = ''       # why the last configure failed, until one succeeds
        self._configured = ExitStack()    # undone at cleanup
        self._active = ExitStack()        # undone at deactivate
        self.diagnostics = DiagnosticsPublisher(self, self._report, self.DIAGNOSTICS_PERIOD_S)

    # --- what a node defines ---------------------------------------------------------------

    def configure(self) -> None:
        """Read the parameters, load the models; StartupError names what is wrong."""

    def activate(self) -> None:
        """Create the publishers and subscriptions (the subscriptions last), start the work;
        then `log_ready`."""

    def health(self) -> Report:
        """/diagnostics while active: (level, message, values)."""
        return OK, 'ok', {}

    # --- what a node uses ------------------------------------------------------------------

    def log_ready(self, what: str) -> None:
        """The one line that says the node is active and what it reads and writes
        (`ready: ...`), written once its subscriptions exist; tools and tests wait for it."""
        self.get_logger().info(f'ready: {what}')

    def read_parameters(self, specs: Iterable[ParameterSpec],
                        apply: Optional[LiveApply] = None) -> SimpleNamespace:
        """Declare the node's parameter table (once; a later configure reads the values again)
        and apply `ros2 param set` of its live ones until cleanup (dec_common.parameters)."""
        specs = tuple(specs)
        config = declare_parameters(self, specs)
        self.release_on_cleanup(self.remove_on_set_parameters_callback,
                                watch_live_parameters(self, specs, config, apply))
        return config

    def release_on_cleanup(self, release: Callable, *args) -> None:
        self._configured.callback(release, *args)

    def release_on_deactivate(self, release: Callable, *args) -> None:
        self._active.callback(release, *args)

    def create_active_publisher(self, *args, **kwargs):
        publisher = self.create_publisher(*args, **kwargs)
        self.release_on_deactivate(self.destroy_publisher, publisher)
        return publisher

    def create_active_subscription(self, *args, **kwargs):
        subscription = self.create_subscription(*args, **kwargs)
        self.release_on_deactivate(self.destroy_subscription, subscription)
        return subscription

    def create_watched_subscription(self, message_type, topic: str, callback, qos, what: str,
                                    parameter: str = '', **kwargs):
        """An active subscription whose silence is named on the console after
        SILENT_INPUT_S, with what the graph carries instead (core/silent_inputs); `what`
        ('audio') and the `parameter` that sets the topic make the message."""
        resolved = self.resolve_topic_name(topic)       # remapped, as the subscription's
        watch = InputWatch(self, [WatchedInput(what, resolved, type_name(message_type),
                                               parameter)], self.SILENT_INPUT_S)
        self.release_on_deactivate(watch.close)
        return self.create_active_subscription(message_type, topic,
                                               watch.heard(resolved, callback), qos, **kwargs)

    def create_active_timer(self, *args, **kwargs):
        timer = self.create_timer(*args, **kwargs)
        self.release_on_deactivate(self.destroy_timer, timer)
        return timer

    # --- bringing the node up and down -----------------------------------------------------

    def bring_up(self) -> None:
        """Configure and activate (autostart); StartupError with the reason if either fails."""
        for transition in (self.trigger_configure, self.trigger_activate):
            if transition() != SUCCESS:
                raise StartupError(self.configure_failure or 'activation failed (see the log)')

    def shut_down(self) -> None:
        """To finalized from wherever it is, releasing everything (a clean exit)."""
        if self.lifecycle_state in (None, FINALIZED):
            return
        try:
            self.trigger_shutdown()
        except Exception:  # noqa: BLE001 - stopped mid-transition (Ctrl-C while configuring)
            self._release()
            self.lifecycle_state = FINALIZED

    def destroy_node(self):
        self.shut_down()
        super().destroy_node()

    # --- the transitions (rclpy's callbacks) -----------------------------------------------

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.configure()
        except StartupError as error:
            self.configure_failure = str(error)
        except Exception as error:  # noqa: BLE001 - rclpy would swallow it without a word
            self.configure_failure = f'{type(error).__name__}: {error}'
            self.get_logger().error(traceback.format_exc())
        else:
            self.configure_failure = ''
            self.lifecycle_state = INACTIVE
            return SUCCESS
        self._configured.close()
        self.get_logger().error(f'configure failed: {self.configure_failure}')
        return FAILURE

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.activate()
        except Exception:  # noqa: BLE001 - stays inactive, with the reason in the log
            self.get_logger().error(f'activate failed: {traceback.format_exc()}')
            self._active.close()
            return FAILURE
        self.lifecycle_state = ACTIVE
        return SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active.close()
        self.lifecycle_state = INACTIVE
        return SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._configured.close()
        self.lifecycle_state = UNCONFIGURED
        return SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self.lifecycle_state = FINALIZED
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self.lifecycle_state = UNCONFIGURED
        return SUCCESS

    def _release(self) -> None:
        self._active.close()
        self._configured.close()

    def _report(self) -> Report:
        state = self.lifecycle_state
        if state == ACTIVE:
            level, message, values = self.health()
        elif state == UNCONFIGURED and self.configure_failure:
            level, message, values = ERROR, f'configure failed: {self.configure_failure}', {}
        else:
            level, message, values = OK, state, {}
        return level, message, {'lifecycle state': state, **values}
