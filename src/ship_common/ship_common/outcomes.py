"""
Why a mission or a route ended: the suite's one vocabulary of outcome kinds (pure).

A mission (ship_mission.time_series.TimeSeries.reason_kind, the batch runner, the fleet, the
campaigns) ends in one of :data:`REASON_KINDS`; a route sent through the FollowPath action
(vf_interfaces; waypoint_manager.route_goal) in one of those or of :data:`ACTION_OUTCOMES`.
vf_interfaces/action/FollowPath.action repeats the words as constants (test_route_goal checks).
"""

COMPLETED = 'completed'     #: the last waypoint was reached
OFF_PATH = 'off_path'       #: a leg end was passed farther off the path than the bound
INFEASIBLE = 'infeasible'   #: a leg was judged infeasible in the estimated current
TIME_LIMIT = 'time_limit'   #: the sim-time limit came first
DIVERGED = 'diverged'       #: the state became NaN or infinite
UNKNOWN = 'unknown'         #: not recorded (e.g. a bag without the end of its mission)
#: Why a mission ended, as data (``TimeSeries.reason_kind``).
REASON_KINDS = (COMPLETED, OFF_PATH, INFEASIBLE, TIME_LIMIT, DIVERGED, UNKNOWN)

CANCELLED = 'cancelled'     #: the client cancelled the goal
PREEMPTED = 'preempted'     #: a newer goal (or a route on /waypoints) replaced the route
REFUSED = 'refused'         #: the route failed the waypoint manager's validation
ABORTED = 'aborted'         #: the suite stopped following it (deactivated, shut down)
#: The outcome kinds only the FollowPath action has.
ACTION_OUTCOMES = (CANCELLED, PREEMPTED, REFUSED, ABORTED)
#: Every outcome kind of the FollowPath action.
OUTCOMES = REASON_KINDS + ACTION_OUTCOMES
