"""
Physical limits every package agrees on (pure: no rclpy).

One home for the numbers that the plant, the autopilot and the analysis must share, so that a
limit is never spelled twice (and two saturation thresholds can not drift apart), and the
one saturation: :func:`saturate` clips to a limit, :func:`is_saturated` tells a value at it.
"""

import math
from typing import Any

from ship_common.xp import ops, Ops

#: The rudder stop: the paper's saturation |delta| <= 35 deg (section 6) and the Esso Osaka's
#: rudder limit [rad]. The autopilot's ``delta_max`` may not exceed it.
RUDDER_STOP_RAD = math.radians(35.0)

#: A command within this of the limit counts as saturated in the metrics [rad].
SATURATION_TOLERANCE_RAD = 1e-9


def saturate(value: Any, limit: Any, xp: Ops | None = None) -> Any:
    """
    Clip ``value`` to [-limit, limit] (a float, or a numpy array elementwise).

    ``xp``: the op namespace of ``value`` when the caller has it (no look-up per call).
    """
    return (xp or ops(value)).clip(value, -limit, limit)


def is_saturated(command: Any, limit: Any) -> Any:
    """
    Return whether ``command`` is at the limit: |command| >= limit - SATURATION_TOLERANCE_RAD.

    A float gives a bool, a numpy array a boolean array (elementwise).
    """
    return abs(command) >= limit - SATURATION_TOLERANCE_RAD
