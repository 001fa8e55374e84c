"""
Mission bags as time series: each recorded message in the column it gives.

A bag becomes columns of the mission time series (the names of
:data:`ship_mission.time_series.COLUMNS`) from what it has. Any rosbag2 bag with /odom serves,
ours or another recorder's (``ros2 bag record -s mcap``: wall-clock log times, no scenario
record).

* Time base: the /odom header stamps (one sample per distinct stamp), never the log times.
* Per-step topics without a stamp (Float64) are put on the nearest preceding /odom by log
  time: our recorder logs them at the sim time of the step they answer, another recorder at
  their arrival, after the state they answer and before the next one (lockstep).
* /odom gives the measured columns (x_m ...); /ground_truth, where recorded, the true motion
  (x ...), else /odom gives both.
* /path_reference (the path reference of each stamp) and the latched /path are decoded for the
  laboratory, which recomputes y_e from them.
* What the bag cannot give is listed in :attr:`RecordedSeries.missing` (column -> what it
  needs); those columns are NaN, never guessed.

What needs the suite's cores and its scenario (the path query: leg, theta, progress and the
state that completed the mission; y_e by eq. 6; the crab angle; the current) is the
laboratory's: :func:`ship_lab.replay.load_series` completes a :class:`RecordedSeries` into the
mission's time series. This module imports none of the cores.
"""

import json
import math
from dataclasses import dataclass, field

import numpy as np

from ship_bags.bag_format import BagError
from ship_bags.bag_reader import BagContents, read_bag
from ship_common.frames import pose_ned_from_enu, PoseENU
from ship_common.registry import float_columns
from ship_ros.ros_conversions import (heading_from_topic, odometry_to_measurement,
                                      path_reference_to_ned)

FLOAT_TOPICS = float_columns()   # {topic: column} (ship_common.registry)


def holes_ns(placement: dict) -> list[tuple[int, int]]:
    """Return the sim-time intervals [a, b) where the recorder could not place messages."""
    return [(int(a), int(b)) for a, b in placement.get('holes_ns', [])]


def gaps_ns(placement: dict) -> list[tuple[str, str, int, int, int]]:
    """
    Return (kind, topic, states, first, last [ns]) of each answer lacking or doubled.

    From the recorder's report (``missing``, ``extra``): a state without its answer on a
    topic (kind ``missing``), or with two (``extra``: a state lost), between ``first``
    and ``last`` inclusive.
    """
    out = []
    for kind in ('missing', 'extra'):
        for topic, m in sorted((placement.get(kind) or {}).items()):
            try:
                out.append((kind, topic, int(m['count']), int(m['first_ns']),
                            int(m['last_ns'])))
            except (KeyError, TypeError, ValueError):
                continue
    return out


def first_gap_ns(placement: dict) -> int | None:
    """Return the earliest sim time [ns] the bag lacks something at (None: nothing)."""
    starts = [a for a, _ in holes_ns(placement)] + [g[3] for g in gaps_ns(placement)]
    return min(starts) if starts else None


@dataclass
class RecordedSeries:
    """The columns a bag's messages give, one sample per /odom stamp, and what they lack."""

    bag: BagContents
    #: t, the true motion (x, y, psi, u, v, r), the measured one (x_m ...), psi_d (NED) and
    #: the Float64 topics' columns
    data: dict[str, np.ndarray]
    stamps_ns: np.ndarray       #: the /odom header stamps
    odom_log_ns: np.ndarray     #: the /odom log times
    missing: dict[str, str] = field(default_factory=dict)   #: column -> what it needs
    sources: dict[str, str] = field(default_factory=dict)   #: column -> where it came from
    placement: dict = field(default_factory=dict)  #: the recorder's report ({} when exact)
    #: log times [ns] of the true /mission_complete messages (None: the bag has no such topic)
    complete_log_ns: list[int] | None = None
    #: (sample, x_p, y_p, gamma_p) of each /path_reference whose stamp is a sample's, in
    #: reading order (None: the bag has none)
    path_reference: list[tuple[int, float, float, float]] | None = None
    ground_truth: bool = False  #: x ... r come from /ground_truth (else from /odom)


def placement_report(bag: BagContents) -> dict:
    """Return our recorder's placement report stored in the bag ({} when exact or unknown)."""
    custom = bag.metadata.get('custom_data') or {}
    if custom.get('placement') != 'inexact':
        return {}
    try:
        rep = json.loads(custom.get('placement_report', '{}'))
    except ValueError:
        rep = {}
    return rep if isinstance(rep, dict) else {}


def path_points(bag: BagContents) -> list[tuple[float, float]] | None:
    """Return the latched /path (ENU poses) as NED points, repeats dropped (None: no path)."""
    if '/path' not in bag.topics:
        return None
    last = None
    for _, msg in bag.decode('/path'):
        last = msg
    if last is None or len(last.poses) < 2:
        return None
    pts: list[tuple[float, float]] = []
    for ps in last.poses:
        ned = pose_ned_from_enu(PoseENU(ps.pose.position.x, ps.pose.position.y, 0.0))
        if not pts or (ned.x, ned.y) != pts[-1]:
            pts.append((ned.x, ned.y))
    return pts


def _odometry(bag: BagContents, path: str) -> tuple[list, np.ndarray]:
    """Return the decoded /odom as (measurements, log times [ns]), one per distinct stamp."""
    if '/odom' not in bag.topics:
        raise BagError('%s: no /odom topic: not a mission bag' % path)
    meas, logs, seen = [], [], set()
    for log_ns, msg in bag.decode('/odom'):
        try:
            m = odometry_to_measurement(msg)
        except (AttributeError, TypeError, ValueError) as exc:
            raise BagError('%s: /odom is not nav_msgs/Odometry as the suite reads it: %s'
                           % (path, exc)) from None
        if m.stamp_ns in seen:        # a lockstep start may repeat the initial state
            continue
        if meas and m.stamp_ns < meas[-1].stamp_ns:
            raise BagError('%s: /odom header stamps go backwards (%d ns after %d ns, message '
                           '%d): not one mission'
                           % (path, m.stamp_ns, meas[-1].stamp_ns, len(meas)))
        seen.add(m.stamp_ns)
        meas.append(m)
        logs.append(log_ns)
    if not meas:
        raise BagError('%s: /odom has no messages' % path)
    return meas, np.array(logs, dtype=np.int64)


def _topics_to_read(have: set[str]) -> set[str]:
    """Return the topics the series needs; /path_reference to recompute y_e or y_e_true."""
    need = {'/odom', '/path', '/mission_complete', '/ground_truth', *FLOAT_TOPICS}
    if '/cross_track_error' in have and '/ground_truth' not in have:
        return need
    return need | {'/path_reference'}


MEASURED = (('x_m', 'x'), ('y_m', 'y'), ('psi_m', 'psi'), ('u_m', 'u'), ('v_m', 'v'),
            ('r_m', 'r'))


def _path_reference(bag: BagContents, stamps: np.ndarray
                    ) -> list[tuple[int, float, float, float]] | None:
    """Return (sample, x_p, y_p, gamma_p) of each /path_reference on a sample's stamp."""
    if '/path_reference' not in bag.topics or not bag.count('/path_reference'):
        return None
    index = {int(s): i for i, s in enumerate(stamps)}
    out = []
    for _, msg in bag.decode('/path_reference'):
        ref = path_reference_to_ned(msg)
        i = index.get(ref.stamp_ns)
        if i is not None:
            out.append((i, ref.x_p, ref.y_p, ref.gamma_p))
    return out


def _ground_truth(bag: BagContents, data: dict, stamps: np.ndarray,
                  sources: dict[str, str]) -> bool:
    """
    Put the true motion of /ground_truth in x, y, psi, u, v, r; return whether there was one.

    The measured columns (x_m ...) keep /odom. Without /ground_truth (a bag of exact sensors,
    or an older one) the truth is /odom itself.
    """
    if '/ground_truth' not in bag.topics or not bag.count('/ground_truth'):
        return False
    index = {int(v): i for i, v in enumerate(stamps)}
    true = {c: np.full(len(stamps), np.nan) for _, c in MEASURED}
    for _, msg in bag.decode('/ground_truth'):
        m = odometry_to_measurement(msg)
        i = index.get(m.stamp_ns)
        if i is not None:
            for c, v in zip(('x', 'y', 'psi', 'u', 'v', 'r'), m[2:8]):
                true[c][i] = v
    data.update(true)
    for c in true:
        sources[c] = '/ground_truth'
    return True


def read_series(path: str) -> RecordedSeries:
    """Read a mission bag's messages into columns; raise BagError for bags that cannot serve."""
    bag = read_bag(path, _topics_to_read)
    meas, odom_log = _odometry(bag, path)
    n = len(meas)
    stamps = np.array([m.stamp_ns for m in meas], dtype=np.int64)
    data = {}
    for key, idx in (('t', 1), ('x', 2), ('y', 3), ('psi', 4), ('u', 5), ('v', 6), ('r', 7)):
        data[key] = np.array([m[idx] for m in meas], dtype=float)
    for measured, key in MEASURED:
        data[measured] = data[key].copy()     # /odom: what the sensors delivered
    missing: dict[str, str] = {}
    sources = {'t': '/odom header stamps'}
    for topic, col in FLOAT_TOPICS.items():
        data[col] = np.full(n, np.nan)
        if topic not in bag.topics or not bag.count(topic):
            missing[col] = topic
            continue
        sources[col] = topic
        logs, values = zip(*((log_ns, float(msg.data)) for log_ns, msg in bag.decode(topic)))
        # Each on the nearest preceding /odom (by log time); the first of a step counts.
        steps = np.searchsorted(odom_log, np.array(logs, dtype=np.int64), side='right') - 1
        ok = steps >= 0
        first_steps, first = np.unique(steps[ok], return_index=True)
        data[col][first_steps] = np.array(values, dtype=float)[ok][first]
    placement = placement_report(bag)
    for a, b in placement.get('holes_ns', []):
        # The recorder lagged and lost states here: its unstamped messages are not on a step
        # for sure, so they are left out.
        hole = (stamps >= a) & (stamps < b)
        for col in FLOAT_TOPICS.values():
            data[col][hole] = np.nan
    for m in (placement.get('extra') or {}).values():
        # Two answers at a state: the next state was lost, the answers are not on their step
        # for sure: left out from the first such state to the last. (A missing answer is
        # left out already: its column has no value at that state.)
        try:
            hole = (stamps >= int(m['first_ns'])) & (stamps <= int(m['last_ns']))
        except (KeyError, TypeError, ValueError):
            continue
        for col in FLOAT_TOPICS.values():
            data[col][hole] = np.nan
    if 'psi_d' not in missing:
        data['psi_d'] = np.array([heading_from_topic(v) if math.isfinite(v) else np.nan
                                  for v in data['psi_d']])
    done = None
    if '/mission_complete' in bag.topics:
        done = [log_ns for log_ns, msg in bag.decode('/mission_complete') if bool(msg.data)]
    truth = _ground_truth(bag, data, stamps, sources)
    return RecordedSeries(bag, data, stamps, odom_log, missing, sources, placement, done,
                          _path_reference(bag, stamps), truth)
