"""A node's health on /diagnostics at 1 Hz (diagnostic_msgs), as ROS tools expect."""

import statistics
from typing import Callable, Dict, Iterable, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from dec_common.core.percentile import percentile

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
Report = Tuple[bytes, str, Dict[str, object]]   # level, message, values


class DiagnosticsPublisher:
    """Calls `collect()` every `period_s` and publishes its (level, message, values)."""

    def __init__(self, node: Node, collect: Callable[[], Report], period_s: float = 1.0,
                 hardware_id: str = ''):
        self._node = node
        self._collect = collect
        self.hardware_id = hardware_id   # may be set later (a managed node, once configured)
        self._publisher = node.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._timer = node.create_timer(period_s, self._publish)

    def _publish(self) -> None:
        level, message, values = self._collect()
        status = DiagnosticStatus(
            level=level, name=f'{self._node.get_name()}', message=message,
            hardware_id=self.hardware_id,
            values=[KeyValue(key=k, value=_text(v)) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(array)


def _text(value: object) -> str:
    # six significant digits: latencies in seconds keep their microseconds
    return f'{value:.6g}' if isinstance(value, float) else str(value)


def percentiles(samples: Iterable[float]) -> Tuple[float, float]:
    """(median, 95th percentile) of `samples`, zeros when there are none."""
    samples = list(samples)
    if not samples:
        return 0.0, 0.0
    return statistics.median(samples), percentile(samples, 0.95)
