"""The lifecycle services called from the test's own process: what `ros2 lifecycle
nodes/get/set` do, without a fresh Python process and DDS participant per command (about 2 s
each on 2 cores). Tests type `ros2 lifecycle` where the command line itself is what they
check, and use this to reach a state.

Humble's ros2lifecycle lists the nodes; the service calls are this module's own, because
the library's wait forever for a response, and a response can be lost: a client that has
just discovered a service may send its request before the server has discovered the
client's response reader (Kilted's rmw_fastrtps then logs "failed to send response
(timeout)"; it hung a test here). Clients are kept per node, every call has a timeout, and a
transition whose response was lost is confirmed by the node's state."""

import time
from typing import Dict, Iterable

import pytest

CALL_TIMEOUT_S = 2.0        # one service call; a lost response is asked again
TRANSITION_TIMEOUT_S = 120  # a configure loads models, on a loaded machine


class LifecycleApi:
    def __init__(self):
        import rclpy
        from dec_common.executors import SingleThreadedSpinner
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('lifecycle_api_test', context=self.context)
        self.executor = SingleThreadedSpinner(context=self.context)
        self.executor.add_node(self.node)
        self._clients: Dict[tuple, object] = {}

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.shutdown()

    def nodes(self) -> set:
        from ros2lifecycle.api import get_node_names
        return {name.full_name for name in get_node_names(node=self.node)}

    def wait_listed(self, names: Iterable[str], timeout: float, running=()) -> None:
        """Every name (without its slash) is a lifecycle node in the graph; fails the test
        after `timeout`, or at once when a process in `running` has exited."""
        wanted = {f'/{name}' for name in names}
        deadline = time.monotonic() + timeout
        while not wanted <= self.nodes():
            for process in running:
                if not process.running():
                    pytest.fail(f'ros2 {" ".join(process.args)} exited with code '
                                f'{process.popen.returncode} before it was listed; log:\n'
                                f'{process.log()[-3000:]}')
            if time.monotonic() > deadline:
                pytest.fail(f'timed out after {timeout} s waiting for lifecycle nodes '
                            f'{sorted(wanted - self.nodes())}')
            self.executor.spin_once(timeout_sec=0.1)

    def states(self, names: Iterable[str]) -> dict:
        """{name: state label} as `ros2 lifecycle get` reads them."""
        return {name: self._state(name).label for name in names}

    def transition(self, names: Iterable[str], label: str) -> None:
        """The transition `label` of each node, all requested at once, looked up among its
        available ones as `ros2 lifecycle set` does; fails the test naming any node that
        did not make it."""
        from lifecycle_msgs.srv import ChangeState
        names = list(names)
        chosen = {name: self._available(name, label) for name in names}
        pending = {}
        for name, description in chosen.items():
            client = self._client(name, ChangeState, 'change_state')
            pending[name] = client.call_async(ChangeState.Request(
                transition=description.transition))
        deadline = time.monotonic() + TRANSITION_TIMEOUT_S
        for name, future in pending.items():
            goal = chosen[name].goal_state.label
            while not future.done():
                self.executor.spin_until_future_complete(future, timeout_sec=CALL_TIMEOUT_S)
                if not future.done() and self._state(name).label == goal:
                    self._client(name, ChangeState, 'change_state').remove_pending_request(
                        future)
                    break           # made it; its response was lost
                assert time.monotonic() < deadline, \
                    f'/{name}: {label} not done after {TRANSITION_TIMEOUT_S} s'
            if future.done():
                assert future.result().success, f'/{name}: {label} failed'

    def _client(self, name: str, service_type, service: str):
        key = (name, service)
        if key not in self._clients:
            self._clients[key] = self.node.create_client(service_type, f'/{name}/{service}')
        return self._clients[key]

    def _call(self, name: str, service_type, service: str, request):
        """The response, asking again after each CALL_TIMEOUT_S without one."""
        client = self._client(name, service_type, service)
        deadline = time.monotonic() + TRANSITION_TIMEOUT_S
        while time.monotonic() < deadline:
            if not client.service_is_ready():
                self.executor.spin_once(timeout_sec=0.1)
                continue
            future = client.call_async(request)
            self.executor.spin_until_future_complete(future, timeout_sec=CALL_TIMEOUT_S)
            if future.done():
                return future.result()
            client.remove_pending_request(future)
        pytest.fail(f'/{name}/{service} did not answer in {TRANSITION_TIMEOUT_S} s')

    def _state(self, name: str):
        from lifecycle_msgs.srv import GetState
        return self._call(name, GetState, 'get_state', GetState.Request()).current_state

    def _available(self, name: str, label: str):
        """The TransitionDescription of `label` from the node's current state."""
        from lifecycle_msgs.srv import GetAvailableTransitions
        response = self._call(name, GetAvailableTransitions, 'get_available_transitions',
                              GetAvailableTransitions.Request())
        labels = {description.transition.label: description
                  for description in response.available_transitions}
        assert label in labels, f'/{name}: no transition {label!r}, only {sorted(labels)}'
        return labels[label]
