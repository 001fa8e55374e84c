"""
Paths through waypoints and the ship's place on them (paper sections 2.1 and 6).

Two paths share one interface, :class:`Path`:

* :class:`StraightPath`, straight legs between consecutive waypoints with a circle of acceptance
  of radius R around each leg's end (Fossen 2011, used in the paper with R = 2 Lpp), and a
  passed-the-end rule so that a ship that misses the circle does not stall;
* :class:`HermitePath`, a C1 cubic Hermite spline through the waypoints (the paper's CHSI),
  parametrised by chord length so the path variable theta is close to arc length [m].

Both end a leg (or the mission) by one rule, :func:`leg_end_rule`: inside the circle of
acceptance, or past the line normal to the path at the leg's end *and* within
``completion_cross_track_bound`` of the path there. A ship that passes the end farther off the
path than that has not done the leg: the mission fails (``PathState.failure``, e.g. 'passed
waypoint 4 at 212 m off the path'), latched until a new path. After a failure the path keeps
the leg it failed on as the reference (the ship is steered back to that leg's line, extended
past its end) and switches no more: nothing is reported complete that was not done.

Both are pure and pass state explicitly: ``ref, state = path.query(x, y, state)``. Coordinates
are NED (x north, y east) [m]; gamma_p is eq. (2), clockwise from North [rad].
``query`` answers for one ship (floats) or many at once (arrays, :mod:`ship_common.xp`): the
same code and fields, one array element per ship (each ship on its own leg); ``switched`` is not
reported for arrays, and ``failure`` is a mask there.
"""

import bisect
import math
import operator
from dataclasses import dataclass, replace
from typing import Any, NamedTuple, Protocol, Sequence

import numpy as np
import numpy.typing as npt

from ship_common.params import ParameterError, param, validate_fields
from ship_common.xp import new_tuple, ops, SCALAR

#: The paper's waypoints (section 6), (north, east) [m].
PAPER_WAYPOINTS: tuple[tuple[float, float], ...] = (
    (40.0, 20.0), (120.0, 25.0), (160.0, 18.0), (200.0, 22.0), (280.0, 5.0), (360.0, 20.0),
    (440.0, 18.0))


#: Hard top of the waypoint manager's ``max_waypoints`` (and of any waypoint list): beyond
#: it a list costs the manager more than a control period to check and to draw on /path.
MAX_WAYPOINTS_LIMIT = 10_000


def _flat(points: Sequence[tuple[float, float]]) -> tuple[float, ...]:
    return tuple(float(c) for p in points for c in p)


@dataclass(frozen=True)
class PathParams:
    """Parameters of the waypoint manager core; defaults are the paper's (section 6)."""

    waypoints_ned: tuple[float, ...] = param(
        _flat(PAPER_WAYPOINTS), 'Waypoints as a flat list of (north, east) pairs in NED', 'm',
        -1e7, 1e7, min_length=4, max_length=2 * MAX_WAYPOINTS_LIMIT)
    path_type: str = param('straight', 'Path between the waypoints: straight legs or a cubic '
                           'Hermite spline', choices=('straight', 'hermite'))
    acceptance_radius: float = param(
        6.5, 'Radius R of the circle of acceptance around each waypoint (paper: 2 Lpp)', 'm',
        0.0, 1e4, low_open=True)
    tangents_ned: tuple[float, ...] = param(
        (), 'Hermite only: user tangents as (north, east) pairs, one per waypoint, any length '
        '(scaled to the chord parametrisation); empty for PCHIP-style tangents', '1', -1e7, 1e7)
    completion_cross_track_bound: float = param(
        20.0, 'Passed-the-end rule: a leg (or the mission) ends past its end line only within '
        'this distance of the path there; farther off, the mission fails', 'm', 0.0, 1e5,
        low_open=True)
    search_window: float = param(
        20.0, 'Hermite only: arc length ahead of the previous theta* searched for the '
        'projection (eq. 7); behind, a quarter of it', 'm', 0.0, 1e4, low_open=True)

    def __post_init__(self) -> None:
        """Validate ranges, then the waypoint list (see :func:`check_waypoints`)."""
        validate_fields(self)
        wps = self.waypoints()
        check_waypoints(wps, self.acceptance_radius)
        if self.tangents_ned:
            if len(self.tangents_ned) != len(self.waypoints_ned):
                raise ParameterError('tangents_ned', 'needs one (north, east) pair per waypoint'
                                     ' (%d values), got %d values'
                                     % (len(self.waypoints_ned), len(self.tangents_ned)))
            tan = np.asarray(self.tangents_ned, dtype=float).reshape(-1, 2)
            for i, t in enumerate(tan):
                if math.hypot(t[0], t[1]) == 0.0:
                    raise ParameterError('tangents_ned', 'tangent %d is zero' % (i + 1))

    def waypoints(self) -> npt.NDArray[np.float64]:
        """Return the waypoints as an (N, 2) array of (north, east) [m]."""
        if len(self.waypoints_ned) % 2:
            raise ParameterError('waypoints_ned', 'needs (north, east) pairs: got an odd number'
                                 ' of values (%d)' % len(self.waypoints_ned))
        return np.asarray(self.waypoints_ned, dtype=float).reshape(-1, 2)


def check_waypoints(wps: npt.NDArray[np.float64], radius: float) -> None:
    """
    Refuse waypoint lists the paths cannot follow.

    At least two finite waypoints, no two consecutive equal, an open path (first != last, as
    section 2.1 requires for a unique theta*), and no leg shorter than the circle of acceptance.
    """
    name = 'waypoints_ned'
    if wps.ndim != 2 or wps.shape[1] != 2 or len(wps) < 2:
        raise ParameterError(name, 'needs at least two waypoints')
    if not np.all(np.isfinite(wps)):
        raise ParameterError(name, 'waypoints must be finite')
    for i in range(len(wps) - 1):
        length = float(math.hypot(*(wps[i + 1] - wps[i])))
        if length == 0.0:
            raise ParameterError(name, 'waypoints %d and %d are equal' % (i + 1, i + 2))
        if length < radius:
            raise ParameterError(name, 'leg %d (waypoint %d to %d) is %.3g m long, shorter than'
                                 ' the circle of acceptance R = %.3g m'
                                 % (i + 1, i + 1, i + 2, length, radius))
    if np.array_equal(wps[0], wps[-1]):
        raise ParameterError(name, 'the path must be open: first and last waypoint are equal')


def check_waypoint_count(n_values: int, max_waypoints: int) -> None:
    """
    Refuse a list of more than ``max_waypoints`` waypoints (``n_values`` flat values).

    The waypoint manager runs it on ``/waypoints`` before it converts the message (a message
    of 100,000 poses froze it 6-8 s) and on ``waypoints_ned``; send_waypoints runs it with the
    running manager's ``max_waypoints``.
    """
    if n_values > 2 * max_waypoints:
        raise ParameterError('waypoints_ned', 'at most %d waypoints (max_waypoints), got %d'
                             % (max_waypoints, (n_values + 1) // 2))


def waypoints_verdict(current: PathParams, waypoints_ned: Sequence[float],
                      max_waypoints: int) -> PathParams:
    """
    Apply the waypoint manager's rules to new waypoints; return the new params or refuse.

    The rules the manager runs when ``waypoints_ned`` is set (from /waypoints or the parameter
    service): at most ``max_waypoints``, every range of :class:`PathParams` and
    :func:`check_waypoints` with the manager's own circle of acceptance R, and its other
    parameters (e.g. user tangents must still give one per waypoint).

    :param current: the manager's parameters (R, path type, tangents, ...)
    :raises ParameterError: the reason the manager gives for refusing them
    """
    check_waypoint_count(len(waypoints_ned), max_waypoints)
    return replace(current, waypoints_ned=tuple(float(c) for c in waypoints_ned))


class PathState(NamedTuple):
    """Where the ship was on the path at the previous query (a named tuple: cheap to make)."""

    leg: int = 0            #: active leg (straight) or spline segment (Hermite), 0-based
    theta: float = 0.0      #: path variable theta* [m] (arc length along the path)
    complete: bool = False  #: the last waypoint was reached (latched)
    failure: str = ''       #: '' or why the mission failed (latched), see leg_end_rule


class PathReference(NamedTuple):
    """Answer to one query: the path-tangential frame for the ship's position (named tuple)."""

    x_p: float          #: origin of the path-tangential frame, north [m]
    y_p: float          #: origin of the path-tangential frame, east [m]
    gamma_p: float      #: path-tangential angle, eq. (2) [rad], clockwise from North
    leg: int            #: active leg or segment, 0-based
    theta: float        #: path variable theta* [m]
    progress: float     #: share of the path's length behind the ship, 0..1
    complete: bool      #: mission complete
    switched: str = ''  #: '' or the rule that switched leg in this query: 'circle' or 'passed'
    failure: str = ''   #: '' or why the mission failed (latched)


def leg_end_masks(dx: Any, dy: Any, ux: Any, uy: Any, radius: float) -> tuple[Any, Any, Any]:
    """
    Return the tests of :func:`leg_end_rule`, elementwise (floats, or arrays of ships).

    :returns: (within the circle of acceptance, past the normal at the end point, distance off
        the path's tangent line at the end point [m])
    """
    xp = ops(dx)
    return (xp.hypot(dx, dy) <= radius, dx * ux + dy * uy >= 0.0, xp.abs(dx * uy - dy * ux))


def leg_end_rule(dx: float, dy: float, ux: float, uy: float, radius: float,
                 bound: float) -> tuple[str, float]:
    """
    Decide whether the ship has ended a leg: the circle of acceptance or the passed-the-end rule.

    :param dx: north of the ship from the leg's end point [m]
    :param dy: east of the ship from the leg's end point [m]
    :param ux: north component of the unit tangent of the path at the end point
    :param uy: east component of the unit tangent of the path at the end point
    :param radius: radius R of the circle of acceptance [m]
    :param bound: cross-track bound of the passed-the-end rule [m]
    :returns: (rule, distance off the path [m]): rule '' (not ended), 'circle' (within R of
        the end point), 'passed' (past the normal at the end, within ``bound`` of the path's
        tangent line there) or 'off' (past it, but farther off: the leg was not done)
    """
    circle, past, off = leg_end_masks(dx, dy, ux, uy, radius)
    if circle:
        return 'circle', 0.0
    if past:
        return ('passed' if off <= bound else 'off'), off
    return '', 0.0


def passed_off_reason(waypoint: int, off: float) -> str:
    """Failure reason of a leg end passed off the path (waypoint 1-based, distance [m])."""
    return 'passed waypoint %d at %.0f m off the path' % (waypoint, off)


class Path(Protocol):
    """What the guidance needs of a path."""

    length: float

    def query(self, x: Any, y: Any, state: PathState) -> tuple[PathReference, PathState]:
        """
        Project the ship's position (north x, east y) [m] onto the path.

        Floats for one ship; arrays for many, ``state`` and the answer one element per ship.
        """

    def sample(self, step: float) -> npt.NDArray[np.float64]:
        """Return points (north, east) [m] along the path, about ``step`` apart."""

    def off_path_reason(self, leg: int, x: float, y: float) -> str:
        """Return :meth:`query`'s failure sentence for a ship at (x, y) that failed on ``leg``."""


def _logic(xp: Any) -> tuple[Any, Any]:
    """Return (not, any) of masks for the namespace ``xp``: Python bools, or arrays of them."""
    if xp is SCALAR:
        return operator.not_, bool
    return operator.invert, lambda m: m.any()


def batch_path_state(n: int) -> PathState:
    """
    Return the initial :class:`PathState` of ``n`` ships (arrays) for ``query``.

    In a batch, ``failure`` is a boolean array (a leg end passed off the path); the reason
    text of :func:`passed_off_reason` is the single-ship query's.
    """
    return PathState(np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n, dtype=bool),
                     np.zeros(n, dtype=bool))


def _failed(state: PathState, n: int) -> npt.NDArray[np.bool_]:
    """Return a batch state's failure flags as a new boolean array."""
    f = state.failure
    if isinstance(f, (str, bool)):
        return np.full(n, bool(f))
    return f | False       # a new array (numpy or JAX)


class StraightPath:
    """Straight legs between waypoints, switched by circle of acceptance or passed end."""

    def __init__(self, waypoints: npt.NDArray[np.float64], radius: float,
                 bound: float = 20.0) -> None:
        check_waypoints(waypoints, radius)
        self.wps = np.asarray(waypoints, dtype=float)
        self.radius = float(radius)
        self.bound = float(bound)
        d = np.diff(self.wps, axis=0)
        self.leg_len = np.hypot(d[:, 0], d[:, 1])
        self.unit = d / self.leg_len[:, None]
        self.gamma = np.arctan2(d[:, 1], d[:, 0])
        self.cum = np.concatenate(([0.0], np.cumsum(self.leg_len)))
        self.length = float(self.cum[-1])
        self.n_legs = len(self.leg_len)
        #: The legs' tables :meth:`query` indexes by leg: waypoint north, east, unit tangent
        #: north, east, arc length at the leg's start, gamma_p. As arrays (many ships), and
        #: the same numbers as Python lists of floats (one ship): a float's arithmetic is that
        #: of a numpy scalar, without the cost of indexing arrays element by element.
        self._tables = (self.wps[:, 0], self.wps[:, 1], self.unit[:, 0], self.unit[:, 1],
                        self.cum, self.gamma)
        self._lists = tuple([float(v) for v in a] for a in self._tables)

    def query(self, x: Any, y: Any, state: PathState) -> tuple[PathReference, PathState]:
        """
        Project onto the active leg, switching legs by :func:`leg_end_rule`.

        One ship (floats; ``switched`` and the failure sentence reported) or many (arrays,
        each ship on its own leg by indexing the tables with its leg; ``switched`` is '' and
        ``failure`` a mask). Each pass switches every ship whose active leg's circle or end
        it has reached, until none switches (at most one pass per leg).
        """
        xp = ops(x)
        not_, any_ = _logic(xp)
        scalar = xp is SCALAR
        take = xp.take
        wx, wy, ux, uy, cum, gamma = self._lists if scalar else self._tables
        last_leg = self.n_legs - 1
        k0 = xp.clip(state.leg, 0, last_leg)
        failed = bool(state.failure) if scalar else _failed(state, len(x))

        def switch(s: tuple) -> tuple:
            # One pass: fail or switch every ship whose active leg's circle or end it reached.
            k, complete, failed, _, by_circle = s
            circle, past, off = leg_end_masks(x - take(wx, k + 1), y - take(wy, k + 1),
                                              take(ux, k), take(uy, k), self.radius)
            open_ = not_(complete) & not_(failed)
            failed = failed | (open_ & not_(circle) & past & (off > self.bound))
            hit = open_ & (circle | (past & (off <= self.bound)))
            last = k == last_leg
            return (xp.where(hit & not_(last), k + 1, k), complete | (hit & last), failed, hit,
                    xp.where(hit, circle, by_circle))

        # Until a pass in which no ship switches (that pass changes nothing else: it fails
        # only ships that are past their leg's end, as the next would), at most one per leg.
        k, complete, failed, _, by_circle = xp.while_loop(
            lambda s: any_(s[3]), switch, (k0, state.complete | False, failed, k0 == k0,
                                           k0 != k0))
        uxk, uyk, wxk, wyk = take(ux, k), take(uy, k), take(wx, k), take(wy, k)
        s = (x - wxk) * uxk + (y - wyk) * uyk
        x_p = wxk + s * uxk
        y_p = wyk + s * uyk
        theta = take(cum, k) + s
        progress = xp.where(complete, 1.0, xp.clip(theta / self.length, 0.0, 1.0))
        if not scalar:
            ref = PathReference(x_p, y_p, take(gamma, k), k, theta, progress, complete, '',
                                failed)
            return ref, PathState(k, theta, complete, failed)
        failure = state.failure or (self.off_path_reason(k, x, y) if failed else '')
        moved = k != k0 or complete != state.complete     # the rule of the last switch
        switched = ('circle' if by_circle else 'passed') if moved else ''
        ref = new_tuple(PathReference, (x_p, y_p, gamma[k], k, theta, progress, complete,
                                        switched, failure))
        return ref, new_tuple(PathState, (k, theta, complete, failure))

    def off_path_reason(self, leg: int, x: float, y: float) -> str:
        """Return :meth:`query`'s failure sentence for a ship at (x, y) that failed on ``leg``."""
        wx, wy, ux, uy, _, _ = self._lists
        off = leg_end_masks(x - wx[leg + 1], y - wy[leg + 1], ux[leg], uy[leg], self.radius)[2]
        return passed_off_reason(leg + 2, off)

    def sample(self, step: float) -> npt.NDArray[np.float64]:
        """Return the waypoints and points about ``step`` apart on each leg."""
        pts = [self.wps[:1]]
        for k in range(self.n_legs):
            n = max(int(math.ceil(self.leg_len[k] / step)), 1)
            t = np.linspace(0.0, 1.0, n + 1)[1:, None]
            pts.append(self.wps[k] + t * (self.wps[k + 1] - self.wps[k]))
        return np.vstack(pts)


def pchip_slopes(h: npt.NDArray[np.float64],
                 y: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """
    Shape-preserving (PCHIP, Fritsch-Carlson / Fritsch-Butland) slopes of one coordinate.

    The rule of scipy's ``PchipInterpolator`` (weighted harmonic mean inside, the
    three-point end rule), kept here because scipy rounds one step differently: it takes
    1 / ((w1 / d0 + w2 / d1) / (w1 + w2)), this (w1 + w2) / (w1 / d0 + w2 / d1). On the
    paper's paths the slopes agree to 3.3e-16 (test_path), but not to the last bit, and a
    last bit of a tangent moves the Hermite runs' results (tools/result_hashes.py: every
    column of paper_curved changes), which must stay as they are.

    :param h: knot spacings, length N-1 (> 0)
    :param y: knot values, length N
    :returns: dy/dtheta at each knot, length N
    """
    n = len(y)
    delta = np.diff(y) / h
    m = np.zeros(n)
    if n == 2:
        m[:] = delta[0]
        return m
    for k in range(1, n - 1):
        d0, d1 = delta[k - 1], delta[k]
        if d0 * d1 > 0.0:
            w1 = 2.0 * h[k] + h[k - 1]
            w2 = h[k] + 2.0 * h[k - 1]
            m[k] = (w1 + w2) / (w1 / d0 + w2 / d1)

    def end(h0: float, h1: float, d0: float, d1: float) -> float:
        s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
        if np.sign(s) != np.sign(d0):
            return 0.0
        if np.sign(d0) != np.sign(d1) and abs(s) > abs(3.0 * d0):
            return 3.0 * d0
        return float(s)

    m[0] = end(h[0], h[1], delta[0], delta[1])
    m[-1] = end(h[-1], h[-2], delta[-1], delta[-2])
    return m


#: Most safeguarded Newton steps of the spline projection. Where the distance is flat or
#: concave (a ship beyond the centre of a tight bend), the steps fall back to bisection; 40
#: halve the 0.5 m bracket to 5e-13 m, so the answer no longer depends on the last bits of its
#: inputs (with 30, 5e-10 m: the compiled fleet's theta* differed from run_batch's by 1.2e-9 m).
PROJECTION_ITERATIONS = 40


def hermite_basis(t: Any) -> tuple[tuple[Any, ...], tuple[Any, ...], tuple[Any, ...]]:
    """
    Cubic Hermite basis polynomials at t in [0, 1] and their first and second t-derivatives.

    On a segment of length h from p0 to p1, with tangents m0, m1 = dp/dtheta at its ends and
    theta = theta_j + h t, the point and its derivatives in theta are::

        p   = h00 p0 + h10 h m0 + h01 p1 + h11 h m1
        p'  = g00 (p0 - p1) / h + g10 m0 + g11 m1
        p'' = k00 (p0 - p1) / h^2 + k10 m0 / h + k11 m1 / h

    :returns: ((h00, h10, h01, h11), (g00, g10, g11), (k00, k10, k11)), floats or arrays like t
    """
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2),
            (6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, 3 * t2 - 2 * t),
            (12 * t - 6, 6 * t - 4, 6 * t - 2))


class HermitePath:
    """
    C1 cubic Hermite spline through the waypoints (CHSI), theta in [0, length] [m].

    Knots are at the cumulative chord lengths. Tangents are PCHIP-style per coordinate by
    default; where both coordinates' slopes vanish at one knot (a cusp), the Catmull-Rom chord
    tangent is used there so that gamma_p (eq. 2) stays defined. User tangents are scaled to
    unit length, which matches the chord parametrisation (|p'| is close to 1).
    """

    def __init__(self, waypoints: npt.NDArray[np.float64],
                 tangents: npt.NDArray[np.float64] | None = None,
                 radius: float = 6.5, search_window: float = 20.0,
                 bound: float = 20.0) -> None:
        check_waypoints(waypoints, radius)
        self.wps = np.asarray(waypoints, dtype=float)
        self.radius = float(radius)
        self.bound = float(bound)
        self.window = float(search_window)
        chord = np.hypot(*np.diff(self.wps, axis=0).T)
        self.knots = np.concatenate(([0.0], np.cumsum(chord)))
        self.h = chord
        n = len(self.wps)
        if tangents is None:
            m = np.column_stack([pchip_slopes(chord, self.wps[:, i]) for i in range(2)])
            for k in range(n):
                if math.hypot(*m[k]) < 1e-12:
                    lo, hi = max(k - 1, 0), min(k + 1, n - 1)
                    m[k] = (self.wps[hi] - self.wps[lo]) / (self.knots[hi] - self.knots[lo])
        else:
            tan = np.asarray(tangents, dtype=float).reshape(n, 2)
            m = tan / np.hypot(tan[:, 0], tan[:, 1])[:, None]
        self.m = m
        self._wps_list = [tuple(map(float, w)) for w in self.wps]
        self._knots_list = [float(k) for k in self.knots]
        self._h_list = [float(h) for h in self.h]
        self._m_list = [tuple(map(float, t)) for t in m]
        self.length = float(self.knots[-1])
        self.n_seg = n - 1
        end_t = self.derivative(self.length)
        self.end_unit = end_t / math.hypot(*end_t)
        #: The last waypoint and the unit tangent there, as floats: the end rule's numbers.
        self._end = (float(self.wps[-1, 0]), float(self.wps[-1, 1]), float(self.end_unit[0]),
                     float(self.end_unit[1]))

    def _locate(self, theta: Any) -> tuple[Any, Any, Any]:
        """
        Locate theta [m] on the spline: (segment j, local parameter t in [0, 1], its length h).

        theta is clipped to [0, length]. A float gives plain numbers (bisect on lists: the hot
        path of :meth:`project`); a numpy array gives arrays, elementwise (searchsorted).
        """
        xp = ops(theta)
        if xp is not SCALAR:
            th = xp.clip(theta, 0.0, self.length)
            j = xp.clip(xp.searchsorted(self.knots, th, side='right') - 1, 0, self.n_seg - 1)
            h = xp.take(self.h, j)
            return j, (th - xp.take(self.knots, j)) / h, h
        th = min(max(theta, 0.0), self.length)
        j = min(max(bisect.bisect_right(self._knots_list, th) - 1, 0), self.n_seg - 1)
        h = self._h_list[j]
        return j, (th - self._knots_list[j]) / h, h

    def point(self, theta: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Return (x_p, y_p)(theta) [m], shape (..., 2)."""
        j, t, h = self._locate(np.asarray(theta, dtype=float))
        (h00, h10, h01, h11), _, _ = hermite_basis(t[..., None])
        hj = h[..., None]
        return (h00 * self.wps[j] + h10 * hj * self.m[j] + h01 * self.wps[j + 1]
                + h11 * hj * self.m[j + 1])

    def derivative(self, theta: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Return (x_p', y_p')(theta), the tangent of eqs. (1)-(2), shape (..., 2)."""
        j, t, h = self._locate(np.asarray(theta, dtype=float))
        _, (g00, g10, g11), _ = hermite_basis(t[..., None])
        return (g00 * (self.wps[j] - self.wps[j + 1]) / h[..., None] + g10 * self.m[j]
                + g11 * self.m[j + 1])

    def gamma(self, theta: float) -> float:
        """Path-tangential angle gamma_p(theta), eq. (2) [rad]."""
        d = self.derivative(theta)
        return float(math.atan2(d[1], d[0]))

    def segment_of(self, theta: float) -> int:
        """Index of the spline segment that holds theta (0-based)."""
        return self._locate(theta)[0]

    def eval_scalar(self, theta: float) -> tuple[float, float, float, float, float, float]:
        """Return (x, y, x', y', x'', y'') at theta, in plain floats (hot path of project)."""
        j, t, h = self._locate(theta)
        (x0, y0), (x1, y1) = self._wps_list[j], self._wps_list[j + 1]
        (mx0, my0), (mx1, my1) = self._m_list[j], self._m_list[j + 1]
        return self._basis(t, h, x0, y0, x1, y1, mx0, my0, mx1, my1)

    def eval_array(self, theta: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], ...]:
        """:meth:`eval_scalar` elementwise: one theta per ship, each on its own segment."""
        j, t, h = self._locate(theta if ops(theta).traced else np.asarray(theta, dtype=float))
        take = ops(j).take
        w0, w1, m0, m1 = take(self.wps, j), take(self.wps, j + 1), take(self.m, j), take(
            self.m, j + 1)
        return self._basis(t, h, w0[:, 0], w0[:, 1], w1[:, 0], w1[:, 1], m0[:, 0], m0[:, 1],
                           m1[:, 0], m1[:, 1])

    def segments_of(self, theta: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """:meth:`segment_of` elementwise."""
        return self._locate(theta if ops(theta).traced else np.asarray(theta, dtype=float))[0]

    @staticmethod
    def _basis(t: Any, h: Any, x0: Any, y0: Any, x1: Any, y1: Any, mx0: Any, my0: Any,
               mx1: Any, my1: Any) -> tuple[Any, ...]:
        """Cubic Hermite point, first and second derivative at t in [0, 1] of a segment."""
        (h00, h10, h01, h11), (g00, d10, d11), (k00, k10, k11) = hermite_basis(t)
        d00 = g00 / h
        e00, e10, e11 = k00 / (h * h), k10 / h, k11 / h
        return (h00 * x0 + h10 * h * mx0 + h01 * x1 + h11 * h * mx1,
                h00 * y0 + h10 * h * my0 + h01 * y1 + h11 * h * my1,
                d00 * (x0 - x1) + d10 * mx0 + d11 * mx1,
                d00 * (y0 - y1) + d10 * my0 + d11 * my1,
                e00 * (x0 - x1) + e10 * mx0 + e11 * mx1,
                e00 * (y0 - y1) + e10 * my0 + e11 * my1)

    def _normal(self, theta: Any, x: Any, y: Any) -> tuple[Any, Any]:
        """
        f(theta) = (p - P) . p' of eq. (5) (zero on the normal line) and its derivative.

        Floats (:meth:`eval_scalar`) or arrays, one theta per ship (:meth:`eval_array`).
        """
        if ops(x) is SCALAR:
            px, py, dx, dy, ddx, ddy = self.eval_scalar(theta)
        else:
            px, py, dx, dy, ddx, ddy = self.eval_array(theta)
        return ((px - x) * dx + (py - y) * dy,
                dx * dx + dy * dy + (px - x) * ddx + (py - y) * ddy)

    def project(self, x: Any, y: Any, theta_prev: Any, step: float = 0.5) -> Any:
        """
        Solve eq. (5)-(7) for theta*: the solution reached from the previous theta*.

        f(theta) = (p(theta) - P) . p'(theta) is half the derivative of the squared distance.
        From theta_prev the search moves the way the distance falls, in steps of ``step`` [m],
        until f changes sign (a local minimum of the distance, i.e. a solution of eq. 5) or the
        window ends (``search_window`` ahead, a quarter of it behind): so the candidate closest
        to the previous theta* is chosen and progress cannot jump to another part of a path
        that passes near itself. The bracket is refined by safeguarded Newton steps.

        One ship (floats) or many (arrays, one element per ship): masks in place of branches,
        each ship leaving the bracket search and the Newton refinement on its own condition,
        so each takes the iterations it takes alone (and gets its answer).
        """
        xp = ops(x)
        not_, any_ = _logic(xp)
        lo = xp.maximum(theta_prev - 0.25 * self.window, 0.0)
        hi = xp.minimum(theta_prev + self.window, self.length)
        th = xp.minimum(xp.maximum(theta_prev, lo), hi)
        f0, _ = self._normal(th, x, y)
        direction = xp.where(f0 > 0.0, -1.0, 1.0)

        def search_step(s: tuple) -> tuple:
            # One step of the bracket search of every ship still searching (masks).
            search, a, b, out, newton = s
            bi = xp.minimum(xp.maximum(a + direction * step, lo), hi)
            # Window or path end: the answer is a (a NaN position ends the search too).
            end = search & ((bi == a) | (bi != bi))
            out = xp.where(end, a, out)
            fb, _ = self._normal(bi, x, y)
            searching = search & not_(end)
            zero = searching & (fb == 0.0)
            out = xp.where(zero, bi, out)
            searching = searching & not_(zero)
            change = searching & ((fb > 0.0) == (f0 < 0.0))
            b = xp.where(search, bi, b)
            go_on = searching & not_(change)
            return go_on, xp.where(go_on, bi, a), b, out, newton | change

        search, a, b, out, newton = xp.while_loop(
            lambda s: any_(s[0]), search_step, (f0 != 0.0, th, th, th, f0 != f0))
        lo_b, hi_b = xp.minimum(a, b), xp.maximum(a, b)

        def newton_step(s: tuple) -> tuple:
            # One safeguarded Newton step of every ship still refining (masks).
            i, active, th, lo_b, hi_b = s
            f, df = self._normal(th, x, y)
            active = active & not_(f == 0.0)
            below = active & (f < 0.0)
            lo_b = xp.where(below, th, lo_b)
            hi_b = xp.where(active & not_(below), th, hi_b)
            rising = df > 0.0
            mid = 0.5 * (lo_b + hi_b)
            new = xp.where(rising, th - f / xp.where(rising, df, 1.0), mid)
            new = xp.where((lo_b < new) & (new < hi_b), new, mid)
            conv = active & (xp.abs(new - th) < 1e-10)
            return i + 1, active & not_(conv), xp.where(active, new, th), lo_b, hi_b

        th = xp.while_loop(lambda s: (s[0] < PROJECTION_ITERATIONS) & any_(s[1]), newton_step,
                           (0, newton, 0.5 * (lo_b + hi_b), lo_b, hi_b))[2]
        return xp.where(newton, th, out)

    def query(self, x: Any, y: Any, state: PathState) -> tuple[PathReference, PathState]:
        """
        Project onto the spline; complete by :func:`leg_end_rule` at the last waypoint.

        The end line (normal to the path at the last waypoint) counts only while theta* is on
        the last segment, so a path that ends near its start does not end at once. One ship
        (floats; ``switched`` and the failure sentence reported) or many (arrays, the
        vectorised :meth:`project`; ``switched`` is '' and ``failure`` a mask).
        """
        xp = ops(x)
        not_, _ = _logic(xp)
        scalar = xp is SCALAR
        complete = state.complete | False
        if scalar:
            theta = state.theta if complete else self.project(x, y, state.theta)
        elif xp.traced:       # no boolean indexing in a trace: project all, keep the open
            theta = xp.where(not_(complete), self.project(x, y, state.theta), state.theta)
        else:
            theta = state.theta.copy()
            open_ = ~complete
            if open_.any():
                theta[open_] = self.project(x[open_], y[open_], state.theta[open_])
        ex, ey, ux, uy = self._end
        seg = self.segment_of(theta) if scalar else self.segments_of(theta)
        circle, past, off = leg_end_masks(x - ex, y - ey, ux, uy, self.radius)
        failed = bool(state.failure) if scalar else _failed(state, len(x))
        open_ = not_(complete) & not_(failed)
        past = past & (seg == self.n_seg - 1)
        failed = failed | (open_ & not_(circle) & past & (off > self.bound))
        done = open_ & (circle | (past & (off <= self.bound)))
        complete = complete | done
        if not scalar:
            px, py, dx, dy, _, _ = self.eval_array(theta)
            progress = xp.where(complete, 1.0, theta / self.length)
            ref = PathReference(px, py, xp.atan2(dy, dx), seg, theta, progress, complete, '',
                                failed)
            return ref, PathState(seg, theta, complete, failed)
        px, py, dx, dy, _, _ = self.eval_scalar(theta)
        failure = state.failure or (passed_off_reason(len(self.wps), off) if failed else '')
        switched = ('circle' if circle else 'passed') if done else ''
        progress = 1.0 if complete else theta / self.length
        ref = new_tuple(PathReference, (px, py, math.atan2(dy, dx), seg, float(theta),
                                        float(progress), complete, switched, failure))
        return ref, new_tuple(PathState, (seg, float(theta), complete, failure))

    def off_path_reason(self, leg: int, x: float, y: float) -> str:
        """Return :meth:`query`'s failure sentence for a ship at (x, y) that failed (any leg)."""
        ex, ey, ux, uy = self._end
        off = leg_end_masks(x - ex, y - ey, ux, uy, self.radius)[2]
        return passed_off_reason(len(self.wps), off)

    def sample(self, step: float) -> npt.NDArray[np.float64]:
        """Return points about ``step`` apart in theta, waypoints included."""
        n = max(int(math.ceil(self.length / step)), 1)
        th = np.union1d(np.linspace(0.0, self.length, n + 1), self.knots)
        return self.point(th)


def sample_step_within(length: float, n_waypoints: int, step: float, max_points: int) -> float:
    """
    Return the sampling step [m] to draw a path with at most ``max_points`` points.

    Both paths' ``sample(step)`` give at most ``length / step + n_waypoints + 2`` points (one
    per ``step`` of arc length, plus the waypoints and both ends), so ``step`` is returned as
    it is when that fits, and otherwise the smallest step that fits: a long path or a fine
    step would otherwise make the /path message, and the memory to build it, grow without
    bound. When even the waypoints alone exceed ``max_points``, the coarsest step (the whole
    length) is returned.

    :param length: arc length of the path [m]
    :param step: the requested spacing [m], > 0
    """
    room = max_points - n_waypoints - 2
    if room < 1:
        return max(length, step)
    if length / step <= room:
        return step
    return length / room


def make_path(params: PathParams) -> Path:
    """Build the path a :class:`PathParams` describes."""
    wps = params.waypoints()
    if params.path_type == 'straight':
        return StraightPath(wps, params.acceptance_radius, params.completion_cross_track_bound)
    tangents = (np.asarray(params.tangents_ned, dtype=float).reshape(-1, 2)
                if params.tangents_ned else None)
    return HermitePath(wps, tangents, params.acceptance_radius, params.search_window,
                       params.completion_cross_track_bound)


__all__ = ['PAPER_WAYPOINTS', 'HermitePath', 'Path', 'PathParams', 'PathReference', 'PathState',
           'StraightPath', 'batch_path_state', 'check_waypoints', 'leg_end_masks', 'leg_end_rule',
           'hermite_basis', 'make_path', 'passed_off_reason', 'pchip_slopes',
           'sample_step_within']
