"""
QoS that meets other people's nodes: sensor subscriptions and incompatible-QoS reports.

:class:`QosWatch` checks, twice a second on the steady clock, every publisher and subscription
of its node against the endpoints on the other side of the topic in the ROS graph (their
offered and requested policies, :func:`ship_common.qos.incompatibility`). An incompatible pair
never matches and DDS says nothing; the watch says it: a WARN status ``<node>: qos`` on
/diagnostics naming both endpoints and both sides' policies, and a log line. It reads the graph
instead of registering rclpy's incompatible-QoS event handlers, which cost a waitable per
entity on every spin of the per-step chain (ship_ros.node_support, fast_publisher).

:meth:`QosWatch.sensor_subscription` makes a subscription for a sensor-like input (/odom,
/speed_through_water) whose reliability a node parameter chooses (``auto``, ``reliable``,
``best_effort``; :data:`ship_common.qos.RELIABILITY_CHOICES`). ``auto`` subscribes reliable
(lossless in lockstep with the suite's own reliable publishers) and, at the first best-effort
publisher it sees, re-creates the subscription best effort, which matches both kinds, and says
so. Messages such a publisher sent before the switch (half a second at most) are lost.
"""

from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from ship_common.qos import incompatibility, wants_best_effort

#: Period of the graph check [s] (steady clock).
CHECK_PERIOD = 0.5


def policies(qos: Any) -> tuple[str, str]:
    """Return ``(reliability, durability)`` of an rclpy QoSProfile, as ship_common.qos reads."""
    return qos.reliability.name.lower(), qos.durability.name.lower()


#: What rmw reports as the node of an endpoint whose participant's node names have not been
#: discovered yet (they come in a message of their own, after the endpoint: seen under load).
UNKNOWN_NODE = '_NODE_NAME_UNKNOWN_'

#: How such an endpoint is named in a log line or a status.
UNDISCOVERED = 'a node not yet discovered'


def _endpoint(info: Any) -> str:
    """Name the node of a graph endpoint: /namespace/name, or :data:`UNDISCOVERED`."""
    if info.node_name == UNKNOWN_NODE:
        return UNDISCOVERED
    ns = info.node_namespace.rstrip('/')
    return '%s/%s' % (ns, info.node_name)


class SensorSubscription:
    """A subscription whose reliability follows a choice (``auto`` adapts to the publishers)."""

    def __init__(self, node: Node, msg_type: Any, topic: str, callback: Callable,
                 choice: str, depth: int = 10, **kwargs: Any) -> None:
        """Subscribe ``topic``; ``choice`` is one of ship_common.qos.RELIABILITY_CHOICES."""
        self.node = node
        self.choice = choice
        self.best_effort = choice == 'best_effort'
        self._args = (msg_type, topic, callback, depth, kwargs)
        self.sub = self._make()

    def _make(self) -> Any:
        msg_type, topic, callback, depth, kwargs = self._args
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT
                         if self.best_effort else ReliabilityPolicy.RELIABLE)
        return self.node.create_subscription(
            msg_type, topic, callback, qos,
            event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False), **kwargs)

    @property
    def reliability(self) -> str:
        """Return the reliability the subscription requests now."""
        return 'best_effort' if self.best_effort else 'reliable'

    def adapt(self) -> str:
        """Turn best effort if the choice and the publishers say so; return what changed."""
        if self.best_effort:
            return ''
        infos = self.node.get_publishers_info_by_topic(self.sub.topic_name)
        offered = [policies(i.qos_profile)[0] for i in infos]
        if not wants_best_effort(self.choice, offered):
            return ''
        who = ', '.join(_endpoint(i) for i in infos if policies(i.qos_profile)[0] ==
                        'best_effort')
        self.node.destroy_subscription(self.sub)
        self.best_effort = True
        self.sub = self._make()
        return ('%s: best-effort publisher (%s): subscription now best effort'
                % (self.sub.topic_name, who))

    def get_publisher_count(self) -> int:
        """Return the number of matched publishers."""
        return self.sub.get_publisher_count()


class QosWatch:
    """Graph check of a node's endpoints; sensor subscriptions that adapt (see the module)."""

    def __init__(self, node: Node, diag: Any = None, period: float = CHECK_PERIOD) -> None:
        """Watch ``node``; report on ``diag`` (a node_support.Diagnostics), if given."""
        self.node = node
        self.diag = diag
        self.sensors: list[SensorSubscription] = []
        self.problems: list[str] = []
        self.notes: list[str] = []
        self.timer = node.create_timer(period, self.check,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    def sensor_subscription(self, msg_type: Any, topic: str, callback: Callable, choice: str,
                            depth: int = 10, **kwargs: Any) -> SensorSubscription:
        """Create a :class:`SensorSubscription` that this watch adapts."""
        s = SensorSubscription(self.node, msg_type, topic, callback, choice, depth, **kwargs)
        self.sensors.append(s)
        return s

    def _own(self, info: Any) -> bool:
        return (info.node_name == self.node.get_name()
                and info.node_namespace == self.node.get_namespace())

    def incompatible(self) -> list[str]:
        """List the incompatible pairs of an own and another endpoint, one line each, sorted."""
        out = []
        me = self.node.get_fully_qualified_name()
        for pub in list(self.node.publishers):
            for info in self.node.get_subscriptions_info_by_topic(pub.topic_name):
                why = '' if self._own(info) else incompatibility(policies(pub.qos_profile),
                                                                 policies(info.qos_profile))
                if why:
                    out.append('%s: publisher %s, subscription %s: %s'
                               % (pub.topic_name, me, _endpoint(info), why))
        for sub in list(self.node.subscriptions):
            for info in self.node.get_publishers_info_by_topic(sub.topic_name):
                why = '' if self._own(info) else incompatibility(policies(info.qos_profile),
                                                                 policies(sub.qos_profile))
                if why:
                    out.append('%s: publisher %s, subscription %s: %s'
                               % (sub.topic_name, _endpoint(info), me, why))
        return sorted(set(out))

    def check(self) -> None:
        """Adapt the sensor subscriptions, then report incompatible pairs (timer)."""
        note_added = False
        for s in self.sensors:
            note = s.adapt()
            note_added = note_added or bool(note)
            if note:
                self.notes.append(note)
                self.node.get_logger().warn(note)
        problems = self.incompatible()
        if problems == self.problems and not note_added:
            return
        for p in problems:
            if p not in self.problems:
                self.node.get_logger().warn('incompatible QoS, no messages flow: %s' % p)
        self.problems = problems
        if self.diag is not None:
            values = {'incompatible_%d' % (i + 1): p for i, p in enumerate(problems)}
            values.update({'adapted_%d' % (i + 1): n for i, n in enumerate(self.notes)})
            self.diag.set_extra('qos', DiagnosticStatus.WARN if problems else DiagnosticStatus.OK,
                                '%d incompatible QoS pair(s)' % len(problems) if problems
                                else 'QoS compatible', **values)
            self.diag.publish()
