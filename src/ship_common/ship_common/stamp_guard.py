"""
Stamp guard: a message stamp judged from both sides, against the last one and the clock (pure).

A controller that integrates over the time between two odometry stamps must not trust the
stamps blindly: one /odom stamped 2e9 s in the future asked the autopilot's reference filter
for ~2e9 RK4 substeps (hours of CPU), and a stamp going backwards gives a negative step.

The guard accepts a stamp that lies at most ``max_step`` after the last accepted one (equal
stamps give a step of 0: lockstep republishes its initial state). It refuses, with a reason,
a stamp that is not finite, and one that goes backwards or jumps ahead of the last accepted
stamp, unless the node clock vouches for it (see below). A refused stamp never becomes the
reference: the stamps after an outlier are judged against the last good one.

The node clock (sim time from /clock, or the wall clock) judges the rest. A first stamp (or
the first after :meth:`StampGuard.reset`) is refused when it lies more than
:data:`MAX_CLOCK_LEAD` ahead of the clock; behind it, it is taken (a node on the wall clock
fed sim stamps from 0 on). A stamp outside the ``max_step`` band of the last accepted one is
taken, as a new reference with a step of 0, only when it lies within ``max_step`` of the
clock: a restarted sim or a replayed bag moves /clock with its stamps and is followed again
once its /clock has arrived; a stamp 68 years ahead is not. The data may lead the clock: the
sim stamps each state with its sim time but publishes /clock only every
``clock_publish_period`` (at most :data:`MAX_CLOCK_LEAD`), so a stamp within ``max_step`` of
the last accepted one is not compared with the clock at all.

The caller holds its safe output (or drops the message) on a refusal and says why.
"""

import math
from typing import NamedTuple

#: Longest time [s] a stamp may lie ahead of (or, to replace the reference, behind) the node
#: clock: the upper bound of the sim's ``clock_publish_period`` (ship_sim.settings), by which
#: sim time on /clock lags the stamps of the data.
MAX_CLOCK_LEAD = 3600.0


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


def ahead_of_clock(t: float, now: float, lead: float = MAX_CLOCK_LEAD) -> str:
    """Return why ``t`` [s] lies too far ahead of the clock's ``now`` [s], or ''."""
    if math.isfinite(now) and not t - now <= lead:
        return ('stamp %.6g s is %.6g s ahead of the node clock (%.6g s), more than %.6g s'
                % (t, t - now, now, lead))
    return ''


class StampGuard:
    """
    Follows the stamps of one input; see the module docstring for the rules.

    ``check(t, now)`` returns the step since the last accepted stamp; only an accepted stamp
    becomes the reference. ``reset()`` forgets it (the next stamp is judged by the clock).
    """

    def __init__(self, max_step: float, max_lead: float = MAX_CLOCK_LEAD) -> None:
        """Create a guard for steps up to ``max_step`` [s], stamps up to ``max_lead`` ahead."""
        self.max_step = max_step
        self.max_lead = max_lead
        self.last: float | None = None

    def check(self, t: float, now: float | None = None) -> StepCheck:
        """
        Check stamp ``t`` [s] against the last accepted one and the clock's ``now`` [s].

        :param now: the node clock [s]; None when there is none (then a first stamp is taken
            and no stamp outside the ``max_step`` band of the last accepted one is)
        """
        verdict = step_since(self.last, t, self.max_step)
        if not math.isfinite(t):
            return verdict
        if self.last is None:
            ahead = '' if now is None else ahead_of_clock(t, now, self.max_lead)
            if ahead:
                return StepCheck(0.0, ahead)
            self.last = t          # a first stamp, not ahead of the clock
            return verdict
        if verdict.ok:
            self.last = t
            return verdict
        if now is not None and math.isfinite(now) and abs(t - now) <= self.max_step:
            self.last = t          # the clock moved with the stamps: a new reference
            return StepCheck(0.0, '')
        return StepCheck(0.0, '%s; the node clock%s does not vouch for it'
                         % (verdict.reason, '' if now is None else ' (%.6g s)' % now))

    def reset(self) -> None:
        """Forget the reference: the next stamp is judged by the clock alone."""
        self.last = None
