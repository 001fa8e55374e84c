"""
Bumpless run-time changes of the guidance (pure: no rclpy), around whichever law runs.

A change of the law or of its parameters while the ship is under way (``ros2 param set
/vf_guidance guidance_law ilos``, ``delta`` 6.5 -> 10) would step the heading command by the
difference of the two laws' outputs at that instant (6.9 deg from the vector field to ILOS on
paper_straight; the rudder then jumps from 18 to 30.7 deg within 0.5 s). Bumpless transfer, as
a controller's switch from manual to automatic does it: at the first evaluation after the change
both the old set-up (its parameters and its state) and the new one are evaluated on the same
input, and their heading difference becomes an offset added to the new law's heading

    psi_d = wrap(psi_new + w offset),   offset = wrap(psi_old - psi_new) at the change,

with a weight ``w`` falling linearly from 1 to 0 over ``duration`` seconds of the steps' own
time. The first command after the change is the one the old set-up would have given (no step);
over the ramp the command moves by the law's own step plus at most ``|offset| dt / duration``
per step (6.9 deg over 10 s at 0.1 s: 0.069 deg); afterwards it is the new law's alone. A second
change during a ramp starts a new ramp from the heading being commanded. The weight follows the
gap rule of :mod:`vf_guidance.guidance`: across a gap (a step longer than
``max_integration_step``) it holds. The wrapper knows nothing of any law: it works on each law's
psi_d as :func:`vf_guidance.guidance.guidance` returns it. Without a change it is the identity
(the output is the law's, bit for bit).
"""

import math
from typing import NamedTuple

from ship_common.angles import wrap_to_pi
from vf_guidance.guidance import (guidance, GuidanceOutput, GuidanceParams, GuidanceState,
                                  integration_step)


#: A ramp with less time than this left has ended [s] (the sum of 100 steps of 0.1 s is
#: 1.9e-15 s short of 10 s).
RAMP_END = 1e-9


class Transition(NamedTuple):
    """An offset on the heading command that ramps out; the default is none."""

    offset: float = 0.0       #: psi_old - psi_new at the change [rad], wrapped
    remaining: float = 0.0    #: time left of the ramp [s]
    duration: float = 0.0     #: length of the ramp [s] (0: no ramp)

    @property
    def active(self) -> bool:
        """True while the offset still counts."""
        return self.remaining > 0.0

    def weight(self) -> float:
        """Return the share of the offset applied now, 1 at the change to 0 at its end."""
        return self.remaining / self.duration if self.active else 0.0


NO_TRANSITION = Transition()


class Before(NamedTuple):
    """The set-up of the previous evaluation, when the parameters changed since."""

    params: GuidanceParams
    state: GuidanceState


def begin(psi_old: float, psi_new: float, duration: float) -> Transition:
    """Start a ramp from heading ``psi_old`` to the new law's ``psi_new`` [rad] (0 s: none)."""
    if not duration > 0.0:
        return NO_TRANSITION
    return Transition(wrap_to_pi(psi_old - psi_new), duration, duration)


def advance(tr: Transition, dt: float) -> Transition:
    """Return the ramp ``dt`` seconds later (none once less than 1 ns of it is left)."""
    if not tr.active:
        return NO_TRANSITION
    left = tr.remaining - dt
    return tr._replace(remaining=left) if left > RAMP_END else NO_TRANSITION


def shape(psi: float, tr: Transition) -> float:
    """Return the heading command [rad]: the law's ``psi`` plus the ramp's share of the offset."""
    if not tr.active:
        return psi
    return wrap_to_pi(psi + tr.weight() * tr.offset)


def bumpless_guidance(x: float, y: float, u: float, v: float, x_p: float, y_p: float,
                      gamma_p: float, state: GuidanceState, params: GuidanceParams,
                      dt: float, tr: Transition, duration: float,
                      before: Before | None = None, psi: float = math.nan,
                      r: float = math.nan
                      ) -> tuple[GuidanceOutput, GuidanceState, Transition]:
    """
    Evaluate the law as :func:`vf_guidance.guidance.guidance`, with a ramp after a change.

    :param state: the law's state for ``params`` (a new law's starts from its initial state)
    :param tr: the ramp returned by the previous call (``NO_TRANSITION`` at first)
    :param duration: length of a ramp started now [s] (0: changes take effect at once)
    :param before: the previous evaluation's parameters and state when the parameters changed
        since then; it starts a ramp (module docstring)
    :param psi: measured heading [rad], and ``r`` yaw rate [rad/s], for laws that use them
    :returns: the output with psi_d shaped (y_e, theta, chi_d and beta are the new law's), the
        law's new state, and the ramp
    """
    tr = advance(tr, integration_step(dt, params.max_integration_step))
    out, new_state = guidance(x, y, u, v, x_p, y_p, gamma_p, state, params, dt, psi, r)
    if before is not None:
        old, _ = guidance(x, y, u, v, x_p, y_p, gamma_p, before.state, before.params, dt,
                          psi, r)
        tr = begin(shape(old.psi_d, tr), out.psi_d, duration)
    if tr.active:
        out = out._replace(psi_d=shape(out.psi_d, tr))
    return out, new_state, tr
