"""Declare a node's parameters from one table and read them back validated.

Each node lists its parameters once as `ParameterSpec`s (name, default, description, range or
choices, and whether it may change at run time). `declare_parameters` declares them with
descriptors, so `ros2 param describe` shows the description, range and read-only flag, and
returns their values; an invalid value raises `StartupError` naming the parameter.

A parameter is either live or read-only, never a silent no-op: `ros2 param set` on a read-only
one is refused by rclpy; a live one is checked against the same range and choices as at
start-up (and by the node's own check), then applied by `watch_live_parameters`.
"""

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterUninitializedException,
)
from rclpy.node import Node

from dec_common.node_runner import StartupError


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: its type is the type of `default`."""

    name: str
    default: Any
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    choices: Tuple[Any, ...] = ()
    # list parameters: whether an empty list is allowed
    allow_empty: bool = False
    # applied when set at run time; otherwise read-only after start-up
    live: bool = False

    def descriptor(self) -> ParameterDescriptor:
        descriptor = ParameterDescriptor(name=self.name, description=self._full_description(),
                                         read_only=not self.live)
        if self.minimum is not None and self.maximum is not None:
            if isinstance(self.default, float):
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(self.minimum), to_value=float(self.maximum), step=0.0)]
            elif isinstance(self.default, int) and not isinstance(self.default, bool):
                descriptor.integer_range = [IntegerRange(
                    from_value=int(self.minimum), to_value=int(self.maximum), step=1)]
        return descriptor

    def _full_description(self) -> str:
        description = self.description
        if self.choices:
            description += f' One of: {", ".join(map(str, self.choices))}.'
        description += ' Can be set at run time.' if self.live else ' Read at start-up only.'
        return description

    def check(self, value: Any) -> None:
        """Raise StartupError when `value` is out of range or not one of the choices."""
        values = value if isinstance(value, (list, tuple)) else [value]
        if isinstance(self.default, (list, tuple)) and not values and not self.allow_empty:
            raise StartupError(f"parameter '{self.name}' must not be an empty list")
        for item in values:
            if self.choices and item not in self.choices:
                raise StartupError(
                    f"parameter '{self.name}' = {item!r} is not one of "
                    f"{', '.join(map(repr, self.choices))}")
            if self.minimum is not None and item < self.minimum:
                raise StartupError(
                    f"parameter '{self.name}' = {item!r} is below its minimum {self.minimum}")
            if self.maximum is not None and item > self.maximum:
                raise StartupError(
                    f"parameter '{self.name}' = {item!r} is above its maximum {self.maximum}")


def declare_parameters(node: Node, specs: Iterable[ParameterSpec]) -> SimpleNamespace:
    """Declare every spec on `node` and return the validated values by name."""
    values = {}
    for spec in specs:
        try:
            parameter = node.declare_parameter(spec.name, spec.default, spec.descriptor())
            value = parameter.value
        except InvalidParameterTypeException as error:
            raise StartupError(
                f"parameter '{spec.name}' has the wrong type: expected "
                f"{_type_name(spec.default)} (e.g. {spec.default!r}); {error}") from None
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
                          apply: Optional[LiveApply] = None) -> None:
    """Apply `ros2 param set` of the live parameters in `specs` to `config`.

    A value outside the spec's range or choices, or refused by `apply`, is refused with the
    reason, and `config` keeps its value. Called once the node is built, so a set request never
    meets a half-built node. Readers see a whole new value: each is one attribute assignment.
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


def _type_name(default: Any) -> str:
    if isinstance(default, bool):
        return 'a boolean'
    if isinstance(default, int):
        return 'an integer'
    if isinstance(default, float):
        return 'a float (write 5.0, not 5)'
    if isinstance(default, str):
        return 'a string'
    if isinstance(default, Sequence):
        return 'a list'
    return type(default).__name__

