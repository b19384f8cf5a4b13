"""The parameter that every node of the stack has for its lifecycle (dec_common.managed_node)."""

from dec_common.core.parameter_spec import ParameterSpec

AUTOSTART_PARAMETER = ParameterSpec(
    'autostart', True,
    'Configure and activate the node at start-up, as a plain node starts. false: it waits '
    'unconfigured for a lifecycle manager or `ros2 lifecycle set <node> configure`, then '
    '`activate`.')
