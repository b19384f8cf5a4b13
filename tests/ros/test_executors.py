"""The stack's executors keep spinning while another thread destroys subscriptions: rclpy's own
raise InvalidHandle out of spin_once when a subscription's QoS event handler is destroyed
between being listed for the wait set and being marked in use (seen in clean-clone runs: the
test process's background spin died and the rest of test_lifecycle heard nothing; a lifecycle
deactivation under a MultiThreadedExecutor does the same to a node). A thread switch after
every bytecode (sys.setswitchinterval) and idle subscriptions widen that window: rclpy's
SingleThreadedExecutor and MultiThreadedExecutor died within 300 churns in each of 8 runs here,
these spinners in none."""

import sys
import threading
import time

import pytest
import rclpy
from std_msgs.msg import String

from dec_common.executors import MultiThreadedSpinner, SingleThreadedSpinner

CHURN_S = 2.0
DELIVERY_TIMEOUT_S = 10.0
IDLE_SUBSCRIPTIONS = 20


@pytest.fixture
def switch_every_bytecode():
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    yield
    sys.setswitchinterval(interval)


@pytest.mark.parametrize('spinner', [SingleThreadedSpinner, MultiThreadedSpinner],
                         ids=lambda kind: kind.__name__)
def test_the_spin_survives_subscriptions_destroyed_on_another_thread(spinner,
                                                                     switch_every_bytecode):
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('executor_churn', context=context)
    executor = spinner(context=context)
    # idle entities lengthen the window between listing the waitables and marking them
    for index in range(IDLE_SUBSCRIPTIONS):
        node.create_subscription(String, f'/idle_{index}', print, 10)
    executor.add_node(node)
    stop, failures = threading.Event(), []

    def spin():
        try:
            while not stop.is_set():
                executor.spin_once(timeout_sec=0.01)
        except BaseException as error:  # noqa: BLE001 - the test's verdict
            failures.append(error)

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    try:
        churns, deadline = 0, time.monotonic() + CHURN_S
        while time.monotonic() < deadline and thread.is_alive():
            node.destroy_subscription(node.create_subscription(String, '/churn', print, 10))
            churns += 1
        assert thread.is_alive(), f'the spin died after {churns} churns: {failures!r}'
        # and it still delivers
        received = threading.Event()
        node.create_subscription(String, '/delivered', lambda _msg: received.set(), 10)
        publisher = node.create_publisher(String, '/delivered', 10)
        deadline = time.monotonic() + DELIVERY_TIMEOUT_S
        while not received.is_set() and time.monotonic() < deadline:
            publisher.publish(String(data='after the churn'))
            received.wait(0.05)
        assert received.is_set(), 'nothing delivered after the churn'
    finally:
        stop.set()
        thread.join(timeout=30)
        executor.shutdown()
        node.destroy_node()
        context.shutdown()
