"""Declare a node's parameters from one table and read them back validated.

Each node lists its parameters once as `ParameterSpec`s (name, default, description, range or
choices, and whether it may change at run time). `declare_parameters` declares them with
descriptors, so `ros2 param describe` shows the description, range and read-only flag, and
returns their values; an invalid value raises `StartupError` naming the parameter.

A parameter is either live or read-only, never a silent no-op: `ros2 param set` on a read-only
one is refused by rclpy; a live one is checked against the same range and choices as at
start-up (and by the node's own check), then applied by `watch_live_parameters`.
"""

from types import SimpleNamespace
from typing import Any, Callable, Dict, Iterable, List, Optional

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterUninitializedException,
)
from rclpy.node import Node

from dec_common.core.parameter_spec import ParameterSpec
from dec_common.core.startup_error import StartupError


def _descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    descriptor = ParameterDescriptor(name=spec.name, description=spec.full_description(),
                                     read_only=not spec.live)
    if spec.minimum is not None and spec.maximum is not None:
        if isinstance(spec.default, float):
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(spec.minimum), to_value=float(spec.maximum), step=0.0)]
        elif isinstance(spec.default, int) and not isinstance(spec.default, bool):
            descriptor.integer_range = [IntegerRange(
                from_value=int(spec.minimum), to_value=int(spec.maximum), step=1)]
    return descriptor


def declare_parameters(node: Node, specs: Iterable[ParameterSpec]) -> SimpleNamespace:
    """Declare every spec on `node` and return the validated values by name."""
    values = {}
    for spec in specs:
        try:
            if node.has_parameter(spec.name):
                # declared before: by a configure before a cleanup, or `autostart` by the
                # managed node itself; its value may have been set since
                value = node.get_parameter(spec.name).value
            else:
                value = node.declare_parameter(spec.name, spec.default,
                                               _descriptor(spec)).value
        except InvalidParameterTypeException as error:
            raise StartupError(
                f"parameter '{spec.name}' has the wrong type: expected "
                f"{spec.type_name()} (e.g. {spec.default!r}); {error}") from None
        except InvalidParameterValueException as error:
            raise StartupError(f"parameter '{spec.name}' has an invalid value: {error}") from None
        except ParameterUninitializedException:
            # an empty YAML list ([]) leaves a declared list parameter unset
            raise StartupError(
                f"parameter '{spec.name}' was given no value (an empty list?)") from None
        if isinstance(value, (list, tuple)) and not isinstance(value, str):
            value = list(value)
        spec.check(value)
        values[spec.name] = value
    return SimpleNamespace(**values)


# A node's own part of a live change, given the proposed configuration (every parameter, with
# the changes) and the changes: it checks them, raising ValueError with the reason to refuse
# them (changing nothing), then updates what the node derives from them.
LiveApply = Callable[[SimpleNamespace, Dict[str, Any]], None]


def watch_live_parameters(node: Node, specs: Iterable[ParameterSpec], config: SimpleNamespace,
                          apply: Optional[LiveApply] = None) -> Callable:
    """Apply `ros2 param set` of the live parameters in `specs` to `config`.

    A value outside the spec's range or choices, or refused by `apply`, is refused with the
    reason, and `config` keeps its value. Readers see a whole new value: each is one attribute
    assignment. Returns the callback, for node.remove_on_set_parameters_callback.
    """
    live = {spec.name: spec for spec in specs if spec.live}

    def on_set(parameters: List) -> SetParametersResult:
        changes = {}
        for parameter in parameters:
            spec = live.get(parameter.name)
            if spec is None:
                continue   # rclpy's own (use_sim_time); read-only ones never get here
            value = parameter.value
            if isinstance(value, (list, tuple)):
                value = list(value)
            try:
                spec.check(value)
            except StartupError as error:
                return SetParametersResult(successful=False, reason=str(error))
            changes[spec.name] = value
        if changes and apply is not None:
            try:
                apply(SimpleNamespace(**{**vars(config), **changes}), changes)
            except ValueError as error:
                return SetParametersResult(successful=False, reason=str(error))
        for name, value in changes.items():
            setattr(config, name, value)
            node.get_logger().info(f'parameter {name} set to {value!r}')
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return on_set
