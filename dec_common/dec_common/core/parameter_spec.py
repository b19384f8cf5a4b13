"""A node parameter as data: name, default (which gives its type), description, range or
choices, and whether it may change at run time; and the check of a value against it.

Free of rclpy, so parameter tables and the functional core import it without ROS;
`dec_common.parameters` declares these on a node.
"""

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

from dec_common.core.startup_error import StartupError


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

    def full_description(self) -> str:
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

    def type_name(self) -> str:
        """How the type is said in an error message."""
        if isinstance(self.default, bool):
            return 'a boolean'
        if isinstance(self.default, int):
            return 'an integer'
        if isinstance(self.default, float):
            return 'a float (write 5.0, not 5)'
        if isinstance(self.default, str):
            return 'a string'
        if isinstance(self.default, Sequence):
            return 'a list'
        return type(self.default).__name__
