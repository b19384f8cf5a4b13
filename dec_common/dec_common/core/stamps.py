"""ROS time stamps as integer nanoseconds, the one form the nodes compare, pair and store.

Works on any object with `sec` and `nanosec` (builtin_interfaces/Time, or rosbags' copy),
so the core and the bag tools use it without rclpy.
"""

from typing import Tuple

NS_PER_S = 1_000_000_000


def stamp_ns(stamp) -> int:
    """A builtin_interfaces/Time (e.g. `header.stamp`) as nanoseconds."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_fields(ns: int) -> Tuple[int, int]:
    """Nanoseconds as (sec, nanosec), the fields of a builtin_interfaces/Time."""
    return divmod(ns, NS_PER_S)
