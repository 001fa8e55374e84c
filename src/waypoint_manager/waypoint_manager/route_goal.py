"""
A route taken as a goal of the FollowPath action, and the course held between routes (pure).

The waypoint manager's action server (waypoint_manager.node) keeps one :class:`GoalRun` per
accepted goal; this module decides what its feedback says and how it ends, without rclpy:

* :func:`feedback` - leg, cross-track error, distance remaining and time to go along the path,
  the current estimate;
* :func:`outcome` - why the route ended, once it has: one of the mission outcome kinds
  (:data:`ship_common.outcomes.OUTCOMES`: the mission's completed, off_path, infeasible,
  time_limit, and the action's own cancelled, preempted, refused, aborted).

Between routes (before the first goal, after one ended for any reason) the ship holds its
course: :class:`HoldLine` is a straight line from where the ship was when the route ended,
along the direction of the leg it was on (before any route: along its heading), and
:func:`hold_reference` the path reference on it, which the guidance follows as any leg. No
turn, no rudder step beyond a normal one, and the current is still compensated: what a
track-control autopilot does when track control ends (it falls back to holding the course).
"""

import math
from typing import NamedTuple

from ship_common.outcomes import (ABORTED, CANCELLED, COMPLETED, INFEASIBLE,  # noqa: F401
                                  OFF_PATH, OUTCOMES, PREEMPTED, REFUSED, TIME_LIMIT)
from vf_guidance.guidance import cross_track_error

#: Path types a goal may name ('' keeps the waypoint manager's own).
GOAL_PATH_TYPES = ('', 'straight', 'hermite')


class GoalRun(NamedTuple):
    """One accepted goal while its route is followed."""

    start_t: float          #: sim time of its acceptance [s]
    legs: int               #: legs of its route
    time_limit: float       #: sim time it may take [s] (0: none)


class Feedback(NamedTuple):
    """What the action's feedback carries (vf_interfaces/action/FollowPath)."""

    leg: int                    #: active leg, 1-based
    legs: int                   #: legs of the route
    cross_track_error: float    #: y_e, eq. (6) [m], positive to starboard
    distance_remaining: float   #: along the path to the last waypoint [m]
    time_to_go: float           #: distance_remaining at the speed over ground [s] (inf: still)
    current_north: float        #: current estimate toward north [m/s]
    current_east: float         #: current estimate toward east [m/s]


def feedback(run: GoalRun, x: float, y: float, u: float, v: float, ref: 'object',
             path_length: float, current_n: float, current_e: float) -> Feedback:
    """
    Return the feedback for the ship at (x, y) NED moving at (u, v) over ground [m/s].

    ``ref`` is its waypoint_manager.path.PathReference (x_p, y_p, gamma_p, leg, progress).
    """
    remaining = max(0.0, (1.0 - ref.progress) * path_length)
    speed = math.hypot(u, v)
    ttg = remaining / speed if speed > 0.0 else (0.0 if remaining == 0.0 else math.inf)
    return Feedback(min(ref.leg + 1, run.legs), run.legs,
                    float(cross_track_error(x, y, ref.x_p, ref.y_p, ref.gamma_p)),
                    remaining, ttg, current_n, current_e)


def outcome(run: GoalRun, t: float, complete: bool, failure: str) -> tuple[str, str] | None:
    """
    Return (kind, reason) once the route ended at sim time ``t``, else None.

    ``failure`` is the waypoint manager's /mission_failed text: 'infeasible ...' for an
    infeasible leg, else a leg end passed off the path.
    """
    if complete:
        return COMPLETED, ('reached the last waypoint %.1f s after the goal (t = %.1f s)'
                           % (t - run.start_t, t))
    if failure:
        return (INFEASIBLE if failure.startswith('infeasible') else OFF_PATH), failure
    if run.time_limit > 0.0 and t - run.start_t >= run.time_limit:
        return TIME_LIMIT, ('time limit %g s reached %.1f s after the goal, before the last '
                            'waypoint' % (run.time_limit, t - run.start_t))
    return None


class HoldLine(NamedTuple):
    """The straight line the ship holds between routes (NED)."""

    x0: float       #: a point of the line, north [m]
    y0: float       #: a point of the line, east [m]
    gamma: float    #: its direction, clockwise from north [rad]
    why: str        #: for people: since when and why it is held


def hold_reference(line: HoldLine, x: float, y: float) -> tuple[float, float, float]:
    """Return the path reference (x_p, y_p, gamma_p) on ``line`` for the ship at (x, y) NED."""
    c, s = math.cos(line.gamma), math.sin(line.gamma)
    along = (x - line.x0) * c + (y - line.y0) * s
    return line.x0 + along * c, line.y0 + along * s, line.gamma
