"""
The one angle-wrap helper of the suite.

Every angle difference in every package goes through :func:`wrap_to_pi`. The convention is
pinned to the half-open interval [-pi, pi): +pi maps to -pi. (ROS ``angles`` uses (-pi, pi];
we pin the other end, as Fossen's ``ssa`` does, and test both ends.)
"""

import math
from typing import Any

TWO_PI = 2.0 * math.pi
_PI = math.pi


def wrap_to_pi(angle: Any) -> Any:
    """
    Wrap an angle to [-pi, pi).

    Works elementwise on numpy arrays too (no branch on the value there).

    :param angle: angle [rad], any finite value (a float or a numpy array)
    :returns: the equivalent angle in [-pi, pi) [rad]; NaN and inf give NaN
    """
    wrapped = (angle + _PI) % TWO_PI - _PI
    # Floating point: (x % 2pi) can round to exactly 2pi for tiny negative x, giving +pi.
    if type(wrapped) is float:      # one angle: the same difference, without float * bool
        return wrapped - TWO_PI if wrapped >= _PI else wrapped - 0.0
    return wrapped - TWO_PI * (wrapped >= _PI)


def angle_diff(a: Any, b: Any) -> Any:
    """
    Return the wrapped difference a - b.

    :param a: angle [rad]
    :param b: angle [rad]
    :returns: wrap_to_pi(a - b) [rad]
    """
    return wrap_to_pi(a - b)
