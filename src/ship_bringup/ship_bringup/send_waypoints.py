"""
Send new waypoints to a running waypoint manager: ``ros2 run ship_bringup send_waypoints``.

Waypoints are given as numbers on the command line, in pairs, or in a YAML file:

* ``send_waypoints X1 Y1 X2 Y2 ...``: ENU pairs in ``map`` (x east, y north) [m], as on the
  topics (REP 103);
* ``send_waypoints --ned N1 E1 N2 E2 ...``: NED pairs (north, east) [m], as ``waypoints_ned``
  in the scenario files;
* ``send_waypoints --file WP.yaml``: a YAML file with ``waypoints_ned`` or ``waypoints_enu``
  (a flat list or a list of pairs), or a scenario file (its waypoint_manager's
  ``waypoints_ned``).

The list is checked as the waypoint manager checks it (at least two, finite, consecutive
points distinct, open path), published once on ``/waypoints`` (nav_msgs/Path in ``map``,
reliable, transient local) when a subscriber is there, and the tool exits 0 once the
subscriber has acknowledged it. Bad input: one line on stderr, exit 2; no subscriber within
``--timeout`` or no acknowledgement: exit 1. Whether the waypoint manager accepted the path it
says on /diagnostics (``waypoints_refused``) and by republishing /path.
"""

import argparse
import math
import sys
import time
from typing import Any

import numpy as np
import yaml

from ship_common.params import ParameterError
from waypoint_manager.path import check_waypoints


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


def waypoints_from_file(path: str) -> list[tuple[float, float]]:
    """Read (north, east) pairs [m] from a YAML waypoint or scenario file."""
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise InputError('cannot read %s: %s' % (path, ' '.join(str(exc).split()))) from exc
    if isinstance(doc, dict) and 'waypoint_manager' in doc:
        doc = (doc['waypoint_manager'] or {}).get('ros__parameters', {})
    if not isinstance(doc, dict):
        raise InputError('%s: expected a mapping with waypoints_ned or waypoints_enu' % path)
    if 'waypoints_ned' in doc:
        return _pairs(doc['waypoints_ned'], path)
    if 'waypoints_enu' in doc:
        return [(n, e) for e, n in _pairs(doc['waypoints_enu'], path)]
    raise InputError('%s: no waypoints_ned or waypoints_enu' % path)


def parse_waypoints(argv: list[str] | None) -> tuple[list[tuple[float, float]], Any]:
    """Parse the command line; return the waypoints as (north, east) pairs [m] and the args."""
    ap = argparse.ArgumentParser(prog='send_waypoints', description=__doc__.splitlines()[1])
    ap.add_argument('values', nargs='*', help='waypoint pairs: ENU (x east, y north) [m], or '
                    'NED (north, east) with --ned')
    ap.add_argument('--ned', action='store_true', help='the pairs are (north, east), as '
                    'waypoints_ned in the scenario files')
    ap.add_argument('--file', help='YAML file with waypoints_ned / waypoints_enu, or a '
                    'scenario file')
    ap.add_argument('--frame-id', default='map', help='frame of the Path (default: map)')
    ap.add_argument('--namespace', default='', help='namespace of the suite (run_mission '
                    '--namespace): publish on /NAME/waypoints')
    ap.add_argument('--timeout', type=float, default=10.0,
                    help='wall seconds to wait for a subscriber and the acknowledgement')
    args = ap.parse_args(argv)
    if args.file and args.values:
        raise InputError('give waypoints on the command line or with --file, not both')
    if args.file:
        pts = waypoints_from_file(args.file)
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


def main(argv: list[str] | None = None) -> int:
    """Send the waypoints; see the module docstring for the exit codes."""
    try:
        pts, args = parse_waypoints(argv)
    except InputError as exc:
        print('send_waypoints: %s' % exc, file=sys.stderr)
        return 2
    import rclpy
    from nav_msgs.msg import Path
    from ship_common.node_support import LATCHED
    from ship_common.ros_conversions import fill_path
    rclpy.init(args=[])
    node = rclpy.create_node('send_waypoints', namespace='/' + args.namespace.strip('/'))
    try:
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
        pub.publish(fill_path(Path(), pts, args.frame_id, node.get_clock().now().nanoseconds))
        if not pub.wait_for_all_acked(rclpy.duration.Duration(
                seconds=max(end - time.monotonic(), 1.0))):
            print('send_waypoints: /waypoints was not acknowledged', file=sys.stderr)
            return 1
        print('send_waypoints: sent %d waypoints (%d legs) on %s in %s'
              % (len(pts), len(pts) - 1, pub.topic_name, args.frame_id))
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
