"""
live_view node: the running mission served to Foxglove over its WebSocket protocol.

``ros2 run ship_bringup live_view --scenario FILE [--port 8765]``, or
``run_mission --live``. It serves on ws://127.0.0.1:PORT (``foxglove-sdk``, subprotocol
``foxglove.sdk.v1``); in Foxglove: *Open connection*, *Foxglove WebSocket*, that URL.

* Every topic the bag recorder records, as recorded: one channel per topic with the bag's
  schema (``ros2msg`` text of :func:`ship_bags.msg_schema.message_definition`) and the CDR
  bytes as they arrived (raw subscriptions: nothing is decoded and encoded again), so the
  panels decode the same messages as the bag. Log times are sim time (/odom and /clock at
  their stamps, the others at the newest of those), and the server's time (``Time``
  capability) is sim time.
* ``/scene`` (foxglove.SceneUpdate, frame ``map``): the path (from /path), the waypoints with
  their circles of acceptance (from the scenario: ``waypoints_ned``, ``acceptance_radius``),
  the ship's outline at its pose (a pointed box of the hull's length and beam) and the current
  arrow (from /current_estimate, 10 m per 1 m/s) at the ship.
* ``path_markers`` (visualization_msgs/MarkerArray, transient local): the path and the waypoints
  with their circles, for RViz.

Latched topics reach late clients (foxglove-sdk has no latching of its own): the last message
of each latched topic (/path, /mission_complete, /mission_failed, /guidance_paused,
/outside_changes) and the static part of /scene (path, waypoints) are kept, and logged again,
at their own log times, whenever a client subscribes to their channel (a ``ServerListener``'s
``on_subscribe``; the server has one sink for all clients, so clients subscribed before get
the copy too: the same message again). Their channels carry the metadata ``durability:
transient_local``. A layout for Foxglove ships as ``docs/foxglove_layout.json``.

Topic names are relative (``-r __ns:=/NS``); the channels carry the suite's names (/odom).
"""

import argparse
import math
import sys
from dataclasses import dataclass
from typing import Any

import foxglove
from foxglove.channels import SceneUpdateChannel
from foxglove.messages import (ArrowPrimitive, Color, LinePrimitive, LinePrimitiveLineType,
                               Point3, Pose, Quaternion, SceneEntity, SceneUpdate, Timestamp,
                               Vector3)
from geometry_msgs.msg import Point
from nav_msgs.msg import Path as PathMsg
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.utilities import remove_ros_args
from visualization_msgs.msg import Marker, MarkerArray

from ship_bags.cdr import decode_stamp_ns, message_class
from ship_bags.msg_schema import message_definition
from ship_common.cdr_peek import NotCdr
from ship_ros.node_support import LATCHED, ParamBinding, run_node
from ship_common import cli
from ship_common.params import param, ParameterError, spec_of, validate_fields
from ship_ros.qos_watch import QosWatch
from ship_common.registry import recorded_topics
from ship_common.scenario import ScenarioError
from ship_mission.suite_config import load_config
from ship_sim.esso_osaka import EssoOsaka

#: Arrow length per current speed [m per m/s] in the scene.
CURRENT_ARROW_SCALE = 10.0
#: Topics whose CDR starts with a header stamp (sim time) or is the clock.
STAMPED = ('/odom', '/path_reference', '/current_estimate', '/path')


@dataclass(frozen=True)
class LiveViewSettings:
    """Parameters of live_view."""

    port: int = param(8765, 'TCP port of the Foxglove WebSocket server on 127.0.0.1 (0: any '
                      'free port, logged)', '1', 0, 65535, read_only=True)

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)


def waypoints_enu(waypoints_ned: tuple[float, ...]) -> list[tuple[float, float]]:
    """Return (x east, y north) [m] of NED pairs (north, east)."""
    return [(waypoints_ned[i + 1], waypoints_ned[i]) for i in range(0, len(waypoints_ned), 2)]


def circle(x: float, y: float, radius: float, n: int = 48) -> list[tuple[float, float]]:
    """Return n + 1 points of a closed circle of ``radius`` [m] about (x, y)."""
    angles = [2.0 * math.pi * k / n for k in range(n + 1)]
    return [(x + radius * math.cos(a), y + radius * math.sin(a)) for a in angles]


def hull_outline(x: float, y: float, yaw: float, length: float, beam: float
                 ) -> list[tuple[float, float]]:
    """Return the closed outline of a hull (pointed bow) at (x, y) with ENU ``yaw`` [rad]."""
    h, b = length / 2.0, beam / 2.0
    body = [(h, 0.0), (0.6 * h, b), (-h, b), (-h, -b), (0.6 * h, -b), (h, 0.0)]
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * px - s * py, y + s * px + c * py) for px, py in body]


def _yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def _stamp(ns: int) -> Timestamp:
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _line(points: list[tuple[float, float]], color: Color, thickness: float = 0.5
          ) -> LinePrimitive:
    return LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=thickness,
                         scale_invariant=False, color=color,
                         points=[Point3(x=px, y=py, z=0.0) for px, py in points])


class _Subscribed(foxglove.ServerListener):
    """Calls ``on_subscribe(topic)`` of the live view when a client subscribes to a channel."""

    def __init__(self, on_subscribe: Any) -> None:
        self.on_subscribe_topic = on_subscribe

    def on_subscribe(self, client: Any, channel: Any) -> None:
        """Give the new subscriber the latched message of the channel, if any."""
        self.on_subscribe_topic(channel.topic)


class LiveView(Node):
    """Raw subscriptions to the suite's topics, served through foxglove-sdk."""

    def __init__(self, scenario: str, **kwargs: Any) -> None:
        """Load the scenario (waypoints, hull); start the server; subscribe."""
        super().__init__('live_view', **kwargs)
        self.settings = ParamBinding(self, LiveViewSettings)
        cfg = load_config(scenario)
        self.waypoints = waypoints_enu(cfg.waypoints.waypoints_ned)
        self.radius = cfg.waypoints.acceptance_radius
        plant = EssoOsaka(cfg.ship, cfg.ship.u0)
        self.length = plant.L
        self.beam = plant.L / 6.0
        # Latched: topic -> (CDR, log time) of its last message; the static scene likewise.
        self.latest: dict[str, tuple[bytes, int]] = {}
        self.latest_scene: tuple[SceneUpdate, int] | None = None
        self.server = foxglove.start_server(name='vf-path-following', host='127.0.0.1',
                                            port=self.settings.value.port,
                                            capabilities=[foxglove.Capability.Time],
                                            server_listener=_Subscribed(self.on_subscribe))
        self.get_logger().info('Foxglove WebSocket server on ws://127.0.0.1:%d'
                               % self.server.port)
        self.sim_ns = 0
        self.path_xy: list[tuple[float, float]] = []
        self.current = (0.0, 0.0)
        self.channels: dict[str, Any] = {}
        self.qos = QosWatch(self)
        self.latched = {t.name for t in recorded_topics() if t.latched}
        for t in recorded_topics():
            schema = foxglove.Schema(name=t.type_name, encoding='ros2msg',
                                     data=message_definition(t.type_name).encode())
            self.channels[t.name] = foxglove.Channel(
                t.name, schema=schema, message_encoding='cdr',
                metadata={'durability': 'transient_local' if t.latched else 'volatile'})
            cb = (lambda data, name=t.name: self.on_message(name, bytes(data)))
            if t.sensor:
                self.qos.sensor_subscription(message_class(t.type_name), t.relative, cb,
                                             'auto', raw=True)
            else:
                self.create_subscription(message_class(t.type_name), t.relative, cb,
                                         LATCHED if t.latched else 10, raw=True)
        self.scene = SceneUpdateChannel('/scene')
        self.pub_markers = self.create_publisher(MarkerArray, 'path_markers', LATCHED)
        self._publish_markers()

    def on_message(self, topic: str, data: bytes) -> None:
        """Forward one message (CDR as received) at sim time; update the scene."""
        try:
            stamp = decode_stamp_ns(data) if topic in ('/odom', '/clock') else None
        except NotCdr as exc:      # a malformed message: not forwarded, the view goes on
            self.get_logger().warn('%s: not forwarded, its stamp cannot be read (%s)'
                                   % (topic, exc), throttle_duration_sec=5.0)
            return
        if stamp is not None and stamp > self.sim_ns:
            self.sim_ns = stamp
            self.server.broadcast_time(stamp)
        # /odom and /clock at their own stamps (the executor may hand a /clock before the
        # /odom of the state before it); the others at the newest sim time seen.
        log_time = self.sim_ns if stamp is None else stamp
        if topic in self.latched:
            self.latest[topic] = (data, log_time)
        self.channels[topic].log(data, log_time=log_time)
        try:
            self._update_scene(topic, data)
        except Exception as exc:      # noqa: B902 - the scene must not stop the forwarding
            self.get_logger().error('scene update from %s failed: %s' % (topic, exc),
                                    throttle_duration_sec=5.0)

    def _update_scene(self, topic: str, data: bytes) -> None:
        if topic == '/odom':
            self._ship(data)
        elif topic == '/path':
            path = deserialize_message(data, PathMsg)
            self.path_xy = [(p.pose.position.x, p.pose.position.y) for p in path.poses]
            self._publish_markers()
            self._static_scene()
        elif topic == '/current_estimate':
            v = deserialize_message(data, message_class('geometry_msgs/msg/Vector3Stamped'))
            self.current = (v.vector.x, v.vector.y)

    def _static_scene(self) -> None:
        path = SceneEntity(timestamp=_stamp(self.sim_ns), frame_id='map', id='path',
                           lines=[_line(self.path_xy, Color(r=0.2, g=0.6, b=1.0, a=1.0))])
        wps = SceneEntity(timestamp=_stamp(self.sim_ns), frame_id='map', id='waypoints',
                          lines=[_line(circle(x, y, self.radius),
                                       Color(r=1.0, g=0.6, b=0.1, a=1.0), 0.3)
                                 for x, y in self.waypoints])
        update = SceneUpdate(entities=[path, wps])
        self.latest_scene = (update, self.sim_ns)
        self.scene.log(update, log_time=self.sim_ns)

    def on_subscribe(self, topic: str) -> None:
        """Log the latched message of ``topic`` again: a client subscribed (server thread)."""
        if topic == '/scene' and self.latest_scene is not None:
            update, log_time = self.latest_scene
            self.scene.log(update, log_time=log_time)
        elif topic in self.latest:
            data, log_time = self.latest[topic]
            self.channels[topic].log(data, log_time=log_time)

    def _ship(self, data: bytes) -> None:
        odom = deserialize_message(data, message_class('nav_msgs/msg/Odometry'))
        p, q = odom.pose.pose.position, odom.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        vx, vy = self.current
        speed = math.hypot(vx, vy)
        arrows = [ArrowPrimitive(
            pose=Pose(position=Vector3(x=p.x, y=p.y, z=0.0),
                      orientation=_yaw_quaternion(math.atan2(vy, vx))),
            shaft_length=CURRENT_ARROW_SCALE * speed, shaft_diameter=0.4, head_length=1.5,
            head_diameter=1.2, color=Color(r=0.1, g=0.9, b=0.4, a=1.0))] if speed > 0.0 else []
        ship = SceneEntity(timestamp=_stamp(self.sim_ns), frame_id='map', id='ship',
                           lines=[_line(hull_outline(p.x, p.y, yaw, self.length, self.beam),
                                        Color(r=1.0, g=1.0, b=1.0, a=1.0), 0.3)],
                           arrows=arrows)
        self.scene.log(SceneUpdate(entities=[ship]), log_time=self.sim_ns)

    def _publish_markers(self) -> None:
        """Publish the latched MarkerArray: the path, the waypoints and their circles."""
        stamp = self.get_clock().now().to_msg()
        markers = []
        if self.path_xy:
            m = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns='path', id=0)
            m.points = [Point(x=x, y=y, z=0.0) for x, y in self.path_xy]
            m.scale.x = 0.5
            m.color.r, m.color.g, m.color.b, m.color.a = 0.2, 0.6, 1.0, 1.0
            markers.append(m)
        for i, (x, y) in enumerate(self.waypoints):
            m = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns='acceptance', id=i)
            m.points = [Point(x=px, y=py, z=0.0) for px, py in circle(x, y, self.radius)]
            m.scale.x = 0.3
            m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.6, 0.1, 1.0
            markers.append(m)
            w = Marker(type=Marker.SPHERE, action=Marker.ADD, ns='waypoints', id=i)
            w.pose.position.x, w.pose.position.y = x, y
            w.pose.orientation.w = 1.0
            w.scale.x = w.scale.y = w.scale.z = 2.0
            w.color.r, w.color.g, w.color.b, w.color.a = 1.0, 0.6, 0.1, 1.0
            markers.append(w)
        for m in markers:
            m.header.frame_id = 'map'
            m.header.stamp = stamp
        self.pub_markers.publish(MarkerArray(markers=markers))

    def destroy_node(self) -> None:
        """Stop the server, then the node."""
        self.server.stop()
        super().destroy_node()


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser (the ROS arguments are removed before it)."""
    ap = argparse.ArgumentParser(prog='live_view', description=__doc__.splitlines()[1])
    cli.add_scenario(ap, default='paper_straight',
                     what='its waypoints, acceptance radius and hull are drawn')
    port = spec_of(LiveViewSettings, 'port')
    ap.add_argument('--port', type=cli.number(port, integer=True), default=None, metavar='PORT',
                    help='%s, %g-%g (default: the port parameter, %d)'
                    % (port.description, port.low, port.high, LiveViewSettings.port))
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run ship_bringup live_view``."""
    argv = sys.argv if argv is None else argv
    args = build_parser().parse_args(remove_ros_args(argv)[1:])
    # --port wins over ``--ros-args -p port:=N`` (a constructor override wins in rclpy)
    kwargs = ({} if args.port is None
              else {'parameter_overrides': [Parameter('port', value=args.port)]})
    try:
        load_config(args.scenario)
    except (ScenarioError, ParameterError, OSError) as exc:
        print('live_view: %s' % ' '.join(str(exc).split()), file=sys.stderr)
        return 2
    try:
        return run_node(lambda: LiveView(args.scenario, **kwargs), argv)
    except RuntimeError as exc:      # the port is taken
        print('live_view: cannot serve: %s' % exc, file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
