"""
The suite's names in one place: its topics and its nodes (pure: no rclpy, no message types).

Every tool that needs a list of topics (the bag recorder, the bag reader, the benchmarks, the
system tests) or of nodes (the bring-up, the benchmarks) takes it from here, so that a topic or a
node added to the suite is added once. Meanings, units and frames are those of
``docs/design.md`` and the topic table of ``docs/frames_and_topics.md`` (generated from it).
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the suite."""

    name: str             #: topic name, e.g. ``/odom``
    type_name: str        #: ROS type, ``pkg/msg/Type``
    publisher: str        #: node that publishes it ('' for users and tools)
    meaning: str          #: quantity, unit, frame and sign
    latched: bool = False     #: transient-local publisher: late joiners get the last message
    per_step: bool = False    #: published with the control steps, by the step chain
    sparse: bool = False      #: per-step, but only every few steps (``/clock``)
    column: str = ''          #: time-series column of a Float64 topic (ship_mission.time_series)
    recorded: bool = True     #: the bag recorder records it
    with_step: bool = False   #: per-step, published by the step from a state to the next
    each_state: bool = False  #: published once for each state, though not per-step
    sensor: bool = False      #: a sensor-like input: subscriptions accept best-effort sources
    depth: int = 1000         #: history depth (keep last) of its publishers (STEP_DEPTH)

    @property
    def relative(self) -> str:
        """Give the name the nodes use, without the leading slash: it follows ``-r __ns:=/NS``."""
        return self.name.lstrip('/')

    def qos(self) -> str:
        """
        Return the QoS of its publishers and subscriptions in words (the docs' topic table).

        Publishers are reliable; a latched topic is transient local with depth 1. A sensor topic's
        subscriptions choose their reliability with a parameter (``auto`` by default: reliable,
        best effort once a best-effort publisher appears, see ship_common.qos).
        """
        durability = 'transient local' if self.latched else 'volatile'
        depth = 1 if self.latched else self.depth
        text = 'reliable, %s, keep last %d' % (durability, depth)
        if self.sensor:
            text += '; subscriptions: auto (reliable or best effort)'
        return text


TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec('/clock', 'rosgraph_msgs/msg/Clock', 'ship_sim',
              'simulation time, every clock_publish_period of sim time (the data carry theirs '
              'in their stamps)', per_step=True, sparse=True),
    TopicSpec('/odom', 'nav_msgs/msg/Odometry', 'ship_sim',
              'pose in map (ENU), twist in base_link (FLU), velocity over ground; stamp = sim '
              'time of the state', per_step=True, sensor=True),
    TopicSpec('/ground_truth', 'nav_msgs/msg/Odometry', 'ship_sim',
              'the true motion /odom measures (with the waves), as /odom; equal to /odom when '
              'the sensors are exact; for the recorder and the metrics only', per_step=True),
    TopicSpec('/rudder_angle', 'std_msgs/msg/Float64', 'ship_sim',
              'actual rudder angle after the servo [rad], positive turns to starboard',
              per_step=True, column='delta'),
    TopicSpec('/shaft_speed', 'std_msgs/msg/Float64', 'ship_sim',
              'propeller shaft speed set by the governor [rev/s]', per_step=True, column='n',
              with_step=True),
    TopicSpec('/speed_through_water', 'std_msgs/msg/Float64', 'ship_sim',
              'surge speed through the water u_r [m/s], as a log measures it', each_state=True,
              sensor=True),
    TopicSpec('/tf', 'tf2_msgs/msg/TFMessage', 'ship_sim',
              'map -> base_link of each state, the pose of /odom (ENU); in a namespace NS the '
              'child frame is NS/base_link, map is shared', each_state=True),
    TopicSpec('/fix', 'sensor_msgs/msg/NavSatFix', 'ship_sim',
              'with publish_fix, instead of /odom: GNSS position (WGS 84) of the measured '
              'state; navsat_adapter turns it into /odom at the datum', sensor=True,
              recorded=False),
    TopicSpec('/heading', 'sensor_msgs/msg/Imu', 'ship_sim',
              'with publish_fix: GNSS compass, orientation = heading as ENU yaw, '
              'angular_velocity.z = yaw rate (z up)', sensor=True, recorded=False),
    TopicSpec('/fix_velocity', 'geometry_msgs/msg/TwistWithCovarianceStamped', 'ship_sim',
              'with publish_fix: velocity over ground in ENU [m/s]', sensor=True,
              recorded=False),
    TopicSpec('/path', 'nav_msgs/msg/Path', 'waypoint_manager', 'planned path in map (ENU)',
              latched=True),
    TopicSpec('/path_reference', 'geometry_msgs/msg/PoseStamped', 'waypoint_manager',
              'path-tangential frame origin and gamma_p in map (ENU yaw); stamp = the '
              'odometry it answers', per_step=True),
    TopicSpec('/mission_complete', 'std_msgs/msg/Bool', 'waypoint_manager',
              'true once the last waypoint is reached', latched=True),
    TopicSpec('/mission_failed', 'std_msgs/msg/String', 'waypoint_manager',
              'why the mission failed (empty while it has not)', latched=True),
    TopicSpec('/current_estimate', 'geometry_msgs/msg/Vector3Stamped', 'waypoint_manager',
              'estimated ocean current in map (ENU) [m/s]', each_state=True),
    TopicSpec('/waypoints', 'nav_msgs/msg/Path', '',
              'new waypoints in map (ENU) at run time (a user or send_waypoints)',
              recorded=False, depth=10),
    TopicSpec('/waypoints_verdict', 'diagnostic_msgs/msg/DiagnosticStatus', 'waypoint_manager',
              'verdict on the last /waypoints: OK accepted or ERROR refused with the reason; '
              'stamp_ns names the message it answers', latched=True, recorded=False),
    TopicSpec('/heading_ref', 'std_msgs/msg/Float64', 'vf_guidance',
              'desired heading psi_d of eq. (43), ENU yaw [rad]', per_step=True, column='psi_d'),
    TopicSpec('/guidance_paused', 'std_msgs/msg/Bool', 'vf_guidance',
              'true while the guidance is paused (no heading reference)', latched=True),
    TopicSpec('/cross_track_error', 'std_msgs/msg/Float64', 'vf_guidance',
              'cross-track error y_e of eq. (6) [m], positive to starboard of the path',
              per_step=True, column='y_e'),
    TopicSpec('/rudder_cmd', 'std_msgs/msg/Float64', 'heading_autopilot',
              'commanded rudder angle [rad], positive turns to starboard, limited to +-35 deg',
              per_step=True, column='delta_c'),
    TopicSpec('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', '',
              'every node: state worth seeing, stale or dropped inputs; incompatible QoS',
              depth=10),
    TopicSpec('/path_markers', 'visualization_msgs/msg/MarkerArray', 'live_view',
              'the path and the waypoints with their circles of acceptance in map (ENU), for '
              'RViz', latched=True, recorded=False),
    TopicSpec('/recorder_ready', 'std_msgs/msg/Bool', 'bag_recorder',
              'true once every per-step publisher has matched every subscription of its topic '
              '(/step_matched), the recorder included', latched=True, recorded=False),
    TopicSpec('/step_matched', 'std_msgs/msg/String', '',
              'every node: how many subscriptions each of its per-step publishers has matched '
              '(JSON, latched; ship_ros.node_support.MatchedReport)', latched=True,
              recorded=False),
    TopicSpec('/outside_changes', 'std_msgs/msg/String', '',
              'run_mission: each change made to the suite from outside during a mission '
              '(JSON: t, node, kind, detail; parameter, lifecycle, pause, route)', latched=True),
    TopicSpec('/recorder_complete', 'std_msgs/msg/Float64', 'bag_recorder',
              'sim time [s] of the latest state whose per-step answers have all reached the '
              'recorder (-1 before the first)', latched=True, recorded=False),
)

_BY_NAME = {t.name: t for t in TOPICS}


def topic(name: str) -> TopicSpec:
    """Return the spec of topic ``name``; KeyError names the unknown topic."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError('%s is not a topic of the suite' % name) from None


def recorded_topics() -> tuple[TopicSpec, ...]:
    """Return the topics the bag recorder records, in registry order."""
    return tuple(t for t in TOPICS if t.recorded)


def per_step_topics() -> tuple[str, ...]:
    """Return the names of the topics published with the control steps (/clock included)."""
    return tuple(t.name for t in TOPICS if t.per_step)


def every_step_topics() -> tuple[str, ...]:
    """Return the names of the topics that carry one message per control step in lockstep."""
    return tuple(t.name for t in TOPICS if t.per_step and not t.sparse)


def answer_topics() -> tuple[str, ...]:
    """Return the per-step topics that answer each state once (every step, not the state)."""
    return tuple(t.name for t in TOPICS if t.per_step and not t.sparse and not t.with_step
                 and t.name != '/odom')


def step_topics() -> tuple[str, ...]:
    """Return the per-step topics published by a step (none after the last state)."""
    return tuple(t.name for t in TOPICS if t.with_step)


def repeated_topics() -> tuple[str, ...]:
    """Return the topics a republished state publishes again (state, /clock, answers)."""
    return tuple(t.name for t in TOPICS
                 if (t.per_step and not t.with_step) or t.each_state)


def float_columns() -> dict[str, str]:
    """Return ``{topic: column}`` of the Float64 topics that are time-series columns."""
    return {t.name: t.column for t in TOPICS if t.column}


@dataclass(frozen=True)
class NodeSpec:
    """One node process of the suite."""

    name: str         #: node name, and the scenario file's section
    package: str      #: ament package
    executable: str   #: ``ros2 run <package> <executable>``


#: The suite's nodes in start order (the producer of time first).
NODES: tuple[NodeSpec, ...] = (
    NodeSpec('ship_sim', 'ship_sim', 'ship_sim_node'),
    NodeSpec('waypoint_manager', 'waypoint_manager', 'waypoint_manager_node'),
    NodeSpec('vf_guidance', 'vf_guidance', 'guidance_node'),
    NodeSpec('heading_autopilot', 'heading_autopilot', 'autopilot_node'),
)

#: Shutdown order: the producer of time first, the recorder last (it flushes the bag).
STOP_ORDER: tuple[str, ...] = ('ship_sim', 'navsat_adapter', 'heading_autopilot', 'vf_guidance',
                               'waypoint_manager', 'live_view', 'bag_recorder')


def node(name: str) -> NodeSpec:
    """Return the spec of node ``name``; KeyError names the unknown node."""
    for n in NODES:
        if n.name == name:
            return n
    raise KeyError('%s is not a node of the suite' % name)
