"""
The supervisor's own node: watches the graph, progress and completion of a mission.

Besides progress it counts the publishers of the topics one mission has exactly one of
(:data:`SINGLE_PUBLISHER`): a second /clock or /odom publisher (or a second guidance or
autopilot) means another mission or a stray node shares the ROS_DOMAIN_ID, and the two would
mix silently.
"""

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Bool, Float64, String

from ship_common.node_support import LATCHED
from ship_common.timeutil import to_seconds
from waypoint_manager import diag_keys as K

#: The sim's /diagnostics status (ship_sim.node): its message starts with 'halted' at a halt.
SIM_STATUS = 'ship_sim: plant'
#: Topics that exactly one node of a mission publishes: the state and the control chain.
SINGLE_PUBLISHER = ('/clock', '/odom', '/path_reference', '/heading_ref', '/rudder_cmd')


class Monitor:
    """A small rclpy node in the supervisor process (its own context)."""

    def __init__(self) -> None:
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node('mission_monitor', context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.sim_time = 0.0
        self.y_e = float('nan')
        self.leg = '-'
        self.complete = False
        self.failure = ''   # why the mission failed: /mission_failed, or an infeasible leg
        self.node.create_subscription(Odometry, '/odom', self._odom, 10)
        self.node.create_subscription(Float64, '/cross_track_error', self._cte, 10)
        self.node.create_subscription(Bool, '/mission_complete', self._done, LATCHED)
        # Deep: a loaded machine can starve this process for seconds, and the waypoint
        # manager's verdict (an infeasible leg) is one message among every node's statuses.
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._diag, 1000)
        self.node.create_subscription(String, '/mission_failed', self._failed, LATCHED)
        # The bag recorder's progress: the latest state whose answers are all in (-1: none).
        self.recorder_complete = -1.0
        self.node.create_subscription(Float64, '/recorder_complete', self._recorded, LATCHED)
        self.sim_halted = False

    def _odom(self, msg: Odometry) -> None:
        self.sim_time = to_seconds(msg.header.stamp.sec, msg.header.stamp.nanosec)

    def _cte(self, msg: Float64) -> None:
        self.y_e = msg.data

    def _recorded(self, msg: Float64) -> None:
        self.recorder_complete = max(self.recorder_complete, float(msg.data))

    def _done(self, msg: Bool) -> None:
        self.complete = self.complete or msg.data

    def _failed(self, msg: String) -> None:
        if msg.data and not self.failure:
            self.failure = msg.data

    def _diag(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name == SIM_STATUS and st.message.startswith('halted'):
                self.sim_halted = True
            if st.name == K.STATUS_NAME:
                vals = {kv.key: kv.value for kv in st.values}
                if K.LEG in vals:
                    self.leg = '%s/%s' % (vals[K.LEG], vals.get(K.LEGS, '?'))
                if vals.get(K.FEASIBILITY) == 'infeasible' and not self.failure:
                    self.failure = 'infeasible %s' % vals.get(K.FEASIBILITY_DETAIL, '?')

    def spin(self, timeout: float) -> None:
        """Process callbacks for up to ``timeout`` seconds."""
        self.executor.spin_once(timeout_sec=timeout)

    def missing(self, names: tuple[str, ...]) -> list[str]:
        """Nodes of ``names`` not (yet) in the graph."""
        present = set(self.node.get_node_names())
        return [n for n in names if n not in present]

    def graph_ready(self, names: tuple[str, ...]) -> bool:
        """Return True when every node of ``names`` is in the graph."""
        return not self.missing(names)

    def publisher_counts(self, topics: tuple[str, ...] = SINGLE_PUBLISHER) -> dict[str, int]:
        """Return {topic: number of publishers in the graph}."""
        return {t: self.node.count_publishers(t) for t in topics}

    def progress_line(self) -> str:
        """One line: sim time, leg, cross-track error."""
        return 't = %7.1f s   leg %-5s   y_e = %+7.2f m' % (self.sim_time, self.leg, self.y_e)

    def close(self) -> None:
        """Destroy the node and shut its context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
