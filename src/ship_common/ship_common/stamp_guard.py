"""
Stamp guard: the time step between two message stamps, bounded (pure, no rclpy).

A controller that integrates over the time between two odometry stamps must not trust the
stamps blindly: one /odom stamped 2e9 s in the future asked the autopilot's reference filter
for ~2e9 RK4 substeps (hours of CPU), and a stamp going backwards gives a negative step. The
guard accepts a stamp when it lies at most ``max_step`` after the previous one (equal stamps
are accepted with a step of 0, as lockstep republishes its initial state); anything else is
refused with a reason, and the refused stamp becomes the new reference, so that a clock that
really jumped (a restarted sim, a replayed bag) is followed again from the next message on.
The caller holds its safe output and restarts its filters on a refusal.
"""

import math
from typing import NamedTuple


class StepCheck(NamedTuple):
    """Verdict on one stamp: the step since the previous stamp, or why it was refused."""

    dt: float      #: step since the previous accepted stamp [s]; 0.0 when refused or first
    reason: str    #: empty when accepted, else a sentence for logs and /diagnostics

    @property
    def ok(self) -> bool:
        """Return True when the stamp was accepted."""
        return not self.reason


def step_since(t_prev: float | None, t: float, max_step: float) -> StepCheck:
    """
    Check the step from ``t_prev`` to ``t`` (both [s]) against ``max_step`` [s].

    :param t_prev: previous stamp, or None for the first one (accepted with dt = 0)
    :returns: the step, or a refusal when ``t`` is not finite, goes backwards, or jumps ahead
        by more than ``max_step``
    """
    if not math.isfinite(t):
        return StepCheck(0.0, 'stamp %r is not finite' % (t,))
    if t_prev is None:
        return StepCheck(0.0, '')
    dt = t - t_prev
    if dt < 0.0:
        return StepCheck(0.0, 'stamp went backwards by %.6g s (from %.6g s to %.6g s)'
                         % (-dt, t_prev, t))
    if not dt <= max_step:
        return StepCheck(0.0, 'stamp jumped %.6g s ahead (from %.6g s to %.6g s), more than '
                         'max_step = %.6g s' % (dt, t_prev, t, max_step))
    return StepCheck(dt, '')


class StampGuard:
    """
    Follows the stamps of one input and refuses steps outside (0, max_step].

    ``check(t)`` returns the step since the previous stamp; whatever the verdict, ``t``
    becomes the previous stamp (see the module docstring). ``reset()`` forgets it.
    """

    def __init__(self, max_step: float) -> None:
        """Create a guard for steps up to ``max_step`` [s]."""
        self.max_step = max_step
        self.last: float | None = None

    def check(self, t: float) -> StepCheck:
        """Check stamp ``t`` [s] against the previous one and remember it."""
        verdict = step_since(self.last, t, self.max_step)
        self.last = t if math.isfinite(t) else None
        return verdict

    def reset(self) -> None:
        """Forget the previous stamp: the next one is accepted as a first stamp."""
        self.last = None
