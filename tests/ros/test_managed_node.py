"""ManagedNode stopped while rclpy is still building it: Ctrl-C inside LifecycleNode's
constructor (seen in a loaded test run: speech_recognition exited 1 with an AttributeError
instead of 'stopped during start-up'). The context's shutdown still destroys the half-built
node; that must be clean."""

import pytest
import rclpy
from rclpy.context import Context
from rclpy.lifecycle import node as lifecycle_node

from dec_common.managed_node import ManagedNode


class _Interrupted(BaseException):
    pass


def test_a_node_interrupted_inside_rclpys_constructor_is_destroyed_cleanly(monkeypatch):
    def interrupted(*_args, **_kwargs):
        raise _Interrupted        # as node_runner's SIGINT handler raises during start-up

    context = Context()
    rclpy.init(context=context)
    monkeypatch.setattr(lifecycle_node.LifecycleNodeMixin, '__init__', interrupted)
    with pytest.raises(_Interrupted) as stopped:
        ManagedNode('half_built', context=context)
    monkeypatch.undo()
    # the exception's traceback holds the half-built node, as in node_runner's handler
    assert stopped.traceback
    context.shutdown()       # Kilted destroys the nodes it tracks, the half-built one too
    assert not context.ok()
