"""
Send new waypoints to a running waypoint manager: ``ros2 run ship_bringup send_waypoints``.

Waypoints are given as numbers on the command line, in pairs, or in a YAML file:

* ``send_waypoints X1 Y1 X2 Y2 ...``: ENU pairs in ``map`` (x east, y north) [m], as on the
  topics (REP 103);
* ``send_waypoints --ned N1 E1 N2 E2 ...``: NED pairs (north, east) [m], as ``waypoints_ned``
  in the scenario files;
* ``send_waypoints --geodetic LAT1 LON1 LAT2 LON2 ... --datum LAT,LON[,ALT]`` (or
  ``--scenario NAME`` for the scenario's datum): latitude, longitude pairs [deg] (WGS 84),
  turned into metres about the datum, the origin of ``map`` (:mod:`ship_common.geodesy`);
* ``send_waypoints --file WP.yaml``: a YAML file with ``waypoints_ned`` or ``waypoints_enu``
  (a flat list or a list of pairs), or ``waypoints_geodetic`` with the datum
  (``datum_lat_deg``, ``datum_lon_deg``, ``datum_alt_m`` beside it, or ``--datum``), or a
  scenario file (its waypoint_manager's waypoints, geodetic ones about its datum).

The tool reports the waypoint manager's verdict, not its own guess:

1. the list's form is checked at once (pairs of finite numbers, at least two, consecutive
   points distinct, open path);
2. once the manager is there (a subscriber on ``/waypoints``), its parameters are read through
   its parameter service (``acceptance_radius``, ``path_type``, ``tangents_ned``,
   ``max_waypoints``, ...) and the list is checked with the manager's own rules and values
   (:func:`waypoint_manager.path.waypoints_verdict`: one Spec, the same checks it runs, its
   circle of acceptance R and ranges);
3. the list is published once on ``/waypoints`` (nav_msgs/Path in ``map``, reliable,
   transient local), stamped with a time that names it, and the tool waits for the manager's
   verdict on ``/waypoints_verdict`` for that stamp.

Exit status: 0 only when the manager accepted the waypoints (``accepted by the waypoint
manager: ...`` on stdout); 2 for input refused before sending (one line on stderr: the
reason, by the manager's rules); 3 when the manager refused them (its reason); 1 when no
manager answered within ``--timeout`` (no subscriber, no parameter service, no verdict);
130 on SIGINT and 143 on SIGTERM (one line, no traceback).
"""

import argparse
import math
import sys
import time
from typing import Any

import numpy as np
import yaml

from ship_common import cli
from ship_common.geodesy import DATUM_KEYS, Datum, GEODETIC_WAYPOINTS_KEY, waypoints_to_ned
from ship_common.interrupts import interruptible
from ship_common.params import from_mapping, ParameterError
from ship_common.scenario import ScenarioError
from waypoint_manager import diag_keys as K
from waypoint_manager.path import (check_waypoints, MAX_WAYPOINTS_LIMIT, PathParams,
                                   waypoints_verdict)

#: The waypoint manager's parameters its verdict depends on (besides the waypoints).
MANAGER_PARAMETERS = ('path_type', 'acceptance_radius', 'tangents_ned',
                      'completion_cross_track_bound', 'search_window', 'max_waypoints')


class InputError(ValueError):
    """Waypoints that cannot be sent."""


def _pairs(values: Any, what: str) -> list[tuple[float, float]]:
    try:
        flat = [float(c) for v in values for c in (v if isinstance(v, (list, tuple)) else [v])]
    except (TypeError, ValueError) as exc:
        raise InputError('%s: numbers expected (%s)' % (what, exc)) from exc
    if len(flat) % 2:
        raise InputError('%s: needs pairs, got an odd number of values (%d)'
                         % (what, len(flat)))
    return [(flat[i], flat[i + 1]) for i in range(0, len(flat), 2)]


def geodetic_pairs(flat: Any, datum: Datum | None, what: str) -> list[tuple[float, float]]:
    """Turn latitude, longitude values [deg] into (north, east) pairs [m] about ``datum``."""
    if datum is None:
        raise InputError('%s: geodetic waypoints need a datum (--datum LAT,LON or '
                         '--scenario with one)' % what)
    pairs = _pairs(flat, what)
    try:
        ned = waypoints_to_ned([c for p in pairs for c in p], datum)
    except ParameterError as exc:
        raise InputError('%s: %s' % (what, exc)) from None
    return [(ned[i], ned[i + 1]) for i in range(0, len(ned), 2)]


def waypoints_from_file(path: str, datum: Datum | None = None) -> list[tuple[float, float]]:
    """Read (north, east) pairs [m] from a YAML waypoint or scenario file."""
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except UnicodeDecodeError as exc:
        raise InputError('cannot read %s: not UTF-8 text (byte 0x%02x at offset %d)'
                         % (path, exc.object[exc.start], exc.start)) from None
    except (OSError, yaml.YAMLError) as exc:
        raise InputError('cannot read %s: %s' % (path, ' '.join(str(exc).split()))) from exc
    if isinstance(doc, dict) and 'waypoint_manager' in doc:
        if GEODETIC_WAYPOINTS_KEY in ((doc['waypoint_manager'] or {}).get('ros__parameters')
                                      or {}):
            return _scenario_waypoints(path)
        doc = (doc['waypoint_manager'] or {}).get('ros__parameters', {})
    if not isinstance(doc, dict):
        raise InputError('%s: expected a mapping with waypoints_ned or waypoints_enu' % path)
    if 'waypoints_ned' in doc:
        return _pairs(doc['waypoints_ned'], path)
    if 'waypoints_enu' in doc:
        return [(n, e) for e, n in _pairs(doc['waypoints_enu'], path)]
    if GEODETIC_WAYPOINTS_KEY in doc:
        given = {k: doc[k] for k in DATUM_KEYS if k in doc}
        if given and datum is None:
            try:
                datum = from_mapping(Datum, given)
            except (ParameterError, TypeError) as exc:
                raise InputError('%s: %s' % (path, exc)) from None
        return geodetic_pairs(doc[GEODETIC_WAYPOINTS_KEY], datum, path)
    raise InputError('%s: no waypoints_ned, waypoints_enu or waypoints_geodetic' % path)


def _scenario_waypoints(path: str) -> list[tuple[float, float]]:
    """Return the waypoints of a scenario file as it loads (geodetic ones about its datum)."""
    from ship_mission.suite_config import load_config
    try:
        flat = load_config(path).waypoints.waypoints_ned
    except (ScenarioError, ParameterError) as exc:
        raise InputError(' '.join(str(exc).split())) from None
    return [(flat[i], flat[i + 1]) for i in range(0, len(flat), 2)]


def scenario_datum(name: str) -> Datum | None:
    """Return the datum of a scenario (None when it gives none)."""
    from ship_mission.suite_config import load_config
    try:
        return load_config(name).datum
    except (ScenarioError, ParameterError) as exc:
        raise InputError(' '.join(str(exc).split())) from None


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of send_waypoints."""
    ap = argparse.ArgumentParser(prog='send_waypoints', description=__doc__.splitlines()[1])
    ap.add_argument('values', nargs='*', metavar='VALUE',
                    help='waypoint pairs: ENU (x east, y north) [m], or NED (north, east) '
                    'with --ned')
    ap.add_argument('--ned', action='store_true', help='the pairs are (north, east), as '
                    'waypoints_ned in the scenario files')
    ap.add_argument('--file', metavar='FILE',
                    help='YAML file with waypoints_ned / waypoints_enu / waypoints_geodetic, '
                    'or a scenario file')
    cli.add_geodetic(ap, 'the VALUEs')
    cli.add_scenario(ap, what='its datum, for --geodetic')
    ap.add_argument('--frame-id', default='map', metavar='FRAME',
                    help='frame of the Path (default: map)')
    ap.add_argument('--namespace', default='', metavar='NS',
                    help='namespace of the suite (run_mission --namespace): publish on '
                    '/NAME/waypoints')
    ap.add_argument('--manager', default='waypoint_manager', metavar='NODE',
                    help='name of the waypoint manager node, whose parameters the list is '
                    'checked with; relative names are in --namespace (default: %(default)s)')
    ap.add_argument('--timeout', type=float, default=10.0, metavar='S',
                    help='wall seconds to wait for the manager and its verdict')
    return ap


def parse_waypoints(argv: list[str] | None) -> tuple[list[tuple[float, float]], Any]:
    """Parse the command line; return the waypoints as (north, east) pairs [m] and the args."""
    args = build_parser().parse_args(argv)
    if args.file and args.values:
        raise InputError('give waypoints on the command line or with --file, not both')
    if args.geodetic and args.ned:
        raise InputError('give --geodetic or --ned, not both')
    datum = args.datum
    if datum is None and args.scenario:
        datum = scenario_datum(args.scenario)
    if args.file:
        pts = waypoints_from_file(args.file, datum)
    elif args.geodetic:
        pts = geodetic_pairs(args.values, datum, 'waypoints')
    else:
        pairs = _pairs(args.values, 'waypoints')
        pts = pairs if args.ned else [(n, e) for e, n in pairs]
    if not (math.isfinite(args.timeout) and args.timeout > 0.0):
        raise InputError('--timeout must be a finite number > 0')
    try:
        check_waypoints(np.asarray(pts, dtype=float).reshape(-1, 2), 0.0)
    except ParameterError as exc:
        raise InputError(str(exc)) from exc
    return pts, args


def current_r(values: dict[str, Any]) -> float:
    """Return the manager's circle of acceptance R [m] (its default if it did not say)."""
    return float(values.get('acceptance_radius', PathParams.acceptance_radius))


def check_with_manager(pts: list[tuple[float, float]], values: dict[str, Any]) -> None:
    """
    Check (north, east) waypoints with the manager's rules and parameter ``values``.

    :raises InputError: the reason the manager would give
    """
    fields = {k: v for k, v in values.items() if k != 'max_waypoints'}
    limit = int(values.get('max_waypoints', MAX_WAYPOINTS_LIMIT))
    try:
        current = from_mapping(PathParams, fields)
        waypoints_verdict(current, [c for p in pts for c in p], limit)
    except ParameterError as exc:
        raise InputError('refused by the rules of the waypoint manager (acceptance_radius = '
                         '%g m, max_waypoints = %d): %s'
                         % (current_r(values), limit, exc)) from None


def _manager_values(node: Any, manager: str, end: float) -> dict[str, Any] | None:
    """
    Read MANAGER_PARAMETERS from the manager's parameter service; None if it is not there.

    One request per name: rclpy answers a request with no values at all when one of its
    names is declared without a value (``tangents_ned`` when the tangents are automatic); such
    a parameter is left out (its default applies, as on the manager).
    """
    import rclpy
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python
    from ship_ros.service_call import call_service
    out: dict[str, Any] = {}
    for n in MANAGER_PARAMETERS:
        res = call_service(node, lambda s: rclpy.spin_once(node, timeout_sec=s), GetParameters,
                           '%s/get_parameters' % manager.rstrip('/'),
                           GetParameters.Request(names=[n]), max(end - time.monotonic(), 0.1))
        if res is None:
            return None
        if len(res.values) == 1:
            out[n] = parameter_value_to_python(res.values[0])
    return out


@interruptible('send_waypoints')
def main(argv: list[str] | None = None) -> int:
    """Send the waypoints; see the module docstring for the exit codes."""
    try:
        pts, args = parse_waypoints(argv)
    except InputError as exc:
        print('send_waypoints: %s' % exc, file=sys.stderr)
        return 2
    import rclpy
    from diagnostic_msgs.msg import DiagnosticStatus
    from nav_msgs.msg import Path
    from ship_ros.node_support import LATCHED
    from ship_ros.ros_conversions import fill_path
    rclpy.init(args=[])
    node = rclpy.create_node('send_waypoints', namespace='/' + args.namespace.strip('/'))
    try:
        verdicts: list[Any] = []
        sub = node.create_subscription(DiagnosticStatus, 'waypoints_verdict', verdicts.append,
                                       LATCHED)
        pub = node.create_publisher(Path, 'waypoints', LATCHED)
        end = time.monotonic() + args.timeout
        while pub.get_subscription_count() < 1:
            if time.monotonic() > end:
                print('send_waypoints: no subscriber on %s within %.0f s (is the '
                      'waypoint manager running, on this ROS_DOMAIN_ID?)'
                      % (pub.topic_name, args.timeout),
                      file=sys.stderr)
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        manager = (args.manager if args.manager.startswith('/')
                   else '%s/%s' % (node.get_namespace().rstrip('/'), args.manager))
        values = _manager_values(node, manager, end)
        if values is None:
            print('send_waypoints: %s answered no parameter request within %.0f s'
                  % (manager, args.timeout), file=sys.stderr)
            return 1
        try:
            check_with_manager(pts, values)
        except InputError as exc:
            print('send_waypoints: %s' % exc, file=sys.stderr)
            return 2
        stamp_ns = node.get_clock().now().nanoseconds
        pub.publish(fill_path(Path(), pts, args.frame_id, stamp_ns))
        mine = str(stamp_ns)
        while True:
            answer = [v for v in verdicts
                      if any(kv.key == K.VERDICT_STAMP and kv.value == mine for kv in v.values)]
            if answer:
                break
            if time.monotonic() > end:
                print('send_waypoints: no verdict from the waypoint manager on '
                      '%s within %.0f s' % (sub.topic_name, args.timeout), file=sys.stderr)
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        verdict = answer[-1]
        if verdict.level != DiagnosticStatus.OK:
            print('send_waypoints: the waypoint manager %s' % verdict.message, file=sys.stderr)
            return 3
        print('send_waypoints: accepted by the waypoint manager: %d waypoints (%d legs) on '
              '%s in %s' % (len(pts), len(pts) - 1, pub.topic_name, args.frame_id))
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
