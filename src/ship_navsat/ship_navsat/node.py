"""
navsat_adapter node: the vessel's GNSS to the suite's ``/odom`` at a datum.

What robot_localization's navsat_transform does for a vessel whose GNSS gives all of its
motion: position from the fix, heading from a GNSS compass, velocity over ground from the
receiver, placed in ``map`` (ENU) whose origin is the datum (``datum_lat_deg``,
``datum_lon_deg``, ``datum_alt_m``; :mod:`ship_common.geodesy`, WGS 84, no flat-earth
shortcut). No filter: the odometry is the GNSS's, one per fix.

Subscribes (relative names; sensor QoS: reliable, or best effort once a best-effort publisher
appears, ship_ros.qos_watch)
    ``fix`` (sensor_msgs/NavSatFix): latitude, longitude, height (a status below STATUS_FIX is
    dropped and counted).
    ``heading`` (sensor_msgs/Imu): the compass heading as the orientation (ENU yaw, REP 103),
    the yaw rate as angular_velocity.z.
    ``fix_velocity`` (geometry_msgs/TwistWithCovarianceStamped): velocity over ground, ENU.
Publishes
    ``odom`` (nav_msgs/Odometry): pose in ``frame_id`` (ENU), twist in ``child_frame_id``
    (FLU), stamped with the fix.
    ``diagnostics``: fixes turned into odometry, dropped inputs with the last reason, the datum.

Which heading and velocity go with a fix: ``pairing`` (:mod:`ship_navsat.assembler`;
``exact`` by default, as the sim publishes them: in lockstep each state then gives one
odometry of that state, so the chain answers it as it answers the sim's own /odom).
"""

from typing import Any

from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, NavSatFix

from ship_common.geodesy import Datum, state_from_gnss
from ship_navsat.assembler import Assembler, FIX, HEADING, VELOCITY
from ship_navsat.settings import NavsatSettings
from ship_ros.gnss_messages import fix_stamp_ns, gnss_from_messages
from ship_ros.node_support import (Diagnostics, fast_publisher, OK, ParamBinding, run_node,
                                   WARN)
from ship_ros.qos_watch import QosWatch
from ship_ros.ros_conversions import fill_odometry, MessageRefused


class NavsatAdapter(Node):
    """Thin node around :func:`ship_common.geodesy.state_from_gnss`."""

    def __init__(self, **kwargs: Any) -> None:
        """Create the node; ``kwargs`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('navsat_adapter', **kwargs)
        self.settings = ParamBinding(self, NavsatSettings)
        self.datum = ParamBinding(self, Datum)
        s = self.settings.value
        self.parts: Assembler = Assembler(s.pairing, int(round(s.max_age * 1e9)))
        self.published = 0
        self.dropped = 0
        self.pub_odom = fast_publisher(self, Odometry, 'odom')
        self.diag = Diagnostics(self, 'navsat_adapter: gnss')
        self.qos = QosWatch(self, self.diag)
        for msg_type, topic, part in ((NavSatFix, 'fix', FIX), (Imu, 'heading', HEADING),
                                      (TwistWithCovarianceStamped, 'fix_velocity', VELOCITY)):
            self.qos.sensor_subscription(msg_type, topic, self._taker(part), 'auto')
        d = self.datum.value
        datum = '%.9f, %.9f, %.3f m' % (d.datum_lat_deg, d.datum_lon_deg, d.datum_alt_m)
        self.diag.set(OK, 'waiting for fix, heading and fix_velocity', datum=datum)

    def _taker(self, part: str) -> Any:
        def take(msg: Any) -> None:
            triple = self.parts.add(part, fix_stamp_ns(msg), msg)
            if triple is None:
                if self.parts.why:
                    self._drop(self.parts.why)
                return
            self._publish(*triple)
        return take

    def _publish(self, stamp_ns: int, fix: NavSatFix, heading: Imu,
                 velocity: TwistWithCovarianceStamped) -> None:
        try:
            sample = gnss_from_messages(fix, heading, velocity)
        except MessageRefused as exc:
            self._drop(exc.reason)
            return
        st = state_from_gnss(sample, self.datum.value)
        s = self.settings.value
        self.pub_odom.publish(fill_odometry(Odometry(), stamp_ns, *st, s.frame_id,
                                            s.child_frame_id))
        self.published += 1
        self.diag.set(OK if not self.dropped else WARN, 'publishing odometry',
                      fixes=self.published, north_m=st.x, east_m=st.y)

    def _drop(self, why: str) -> None:
        self.dropped += 1
        self.diag.set(WARN, 'dropped: %s' % why, dropped=self.dropped, last_dropped=why)
        self.get_logger().warn('dropped %s (%d so far)' % (why, self.dropped),
                               throttle_duration_sec=5.0)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run ship_navsat navsat_adapter_node``."""
    return run_node(NavsatAdapter, args)


if __name__ == '__main__':
    raise SystemExit(main())
