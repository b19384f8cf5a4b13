"""Declare a node's parameters from one table and read them back validated.

Each node lists its parameters once as `ParameterSpec`s (name, default, description, range or
choices). `declare_parameters` declares them with descriptors, so `ros2 param describe` shows
the description and range, and returns their values; an invalid value raises `StartupError`
naming the parameter.
"""

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Iterable, Optional, Sequence, Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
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

    def descriptor(self) -> ParameterDescriptor:
        descriptor = ParameterDescriptor(name=self.name, description=self._full_description())
        if self.minimum is not None and self.maximum is not None:
            if isinstance(self.default, float):
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(self.minimum), to_value=float(self.maximum), step=0.0)]
            elif isinstance(self.default, int) and not isinstance(self.default, bool):
                descriptor.integer_range = [IntegerRange(
                    from_value=int(self.minimum), to_value=int(self.maximum), step=1)]
        return descriptor

    def _full_description(self) -> str:
        if self.choices:
            return f'{self.description} One of: {", ".join(map(str, self.choices))}.'
        return self.description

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

