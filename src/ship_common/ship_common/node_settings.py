"""
Settings every suite node shares (pure: no rclpy), beside each node's own settings module.

* :class:`LifecycleSettings`: the start-up of a managed node and its lock
  (``ship_ros.lifecycle``);
* :func:`reliability_param`: the one spec of a sensor subscription's reliability parameter
  (``odom_reliability`` and the like; the choices and their meaning: ``ship_common.qos``).
"""

from dataclasses import dataclass
from typing import Any

from ship_common.params import param, validate_fields
from ship_common.qos import RELIABILITY_CHOICES


def reliability_param(subscription: str = 'the odometry subscription') -> Any:
    """Return the read-only spec of a sensor subscription's reliability (default ``auto``)."""
    return param('auto', 'Reliability of %s: auto (reliable, best effort once a best-effort '
                 'publisher appears), reliable or best_effort' % subscription,
                 choices=RELIABILITY_CHOICES, read_only=True)


@dataclass(frozen=True)
class LifecycleSettings:
    """Start-up of a managed node, and whether it takes changes while active."""

    autostart: bool = param(True, 'Configure and activate at start-up (false: wait for a '
                            'supervisor to drive the lifecycle transitions)', read_only=True)
    locked: bool = param(False, 'While active, refuse every change from outside: parameter '
                         'sets, lifecycle transitions, pause and resume, new routes '
                         '(run_mission --locked sets it)', read_only=True)

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)
