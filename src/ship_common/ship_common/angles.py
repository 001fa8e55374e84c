"""
The one angle-wrap helper of the suite.

Every angle difference in every package goes through :func:`wrap_to_pi`. The convention is
pinned to the half-open interval [-pi, pi): +pi maps to -pi. (ROS ``angles`` uses (-pi, pi];
we pin the other end, as Fossen's ``ssa`` does, and test both ends.)
"""

import math

TWO_PI = 2.0 * math.pi


def wrap_to_pi(angle: float) -> float:
    """
    Wrap an angle to [-pi, pi).

    :param angle: angle [rad], any finite value
    :returns: the equivalent angle in [-pi, pi) [rad]; NaN and inf give NaN
    """
    wrapped = (angle + math.pi) % TWO_PI - math.pi
    # Floating point: (x % 2pi) can round to exactly 2pi for tiny negative x, giving +pi.
    if wrapped >= math.pi:
        wrapped -= TWO_PI
    return wrapped


def angle_diff(a: float, b: float) -> float:
    """
    Return the wrapped difference a - b.

    :param a: angle [rad]
    :param b: angle [rad]
    :returns: wrap_to_pi(a - b) [rad]
    """
    return wrap_to_pi(a - b)
