"""The node-level settings of waypoint_manager (pure: no rclpy; the scenario checks read them)."""

from dataclasses import dataclass

from ship_common.node_settings import reliability_param
from ship_common.params import param, validate_fields
from waypoint_manager.path import MAX_WAYPOINTS_LIMIT


@dataclass(frozen=True)
class WaypointNodeSettings:
    """Node-level settings of waypoint_manager."""

    path_sample_step: float = param(0.5, 'Spacing of the points published on /path', 'm',
                                    0.0, 100.0, low_open=True)
    path_max_points: int = param(20000, 'Most points on /path (1.4 MB; about 1 s to build and '
                                 'serialize on a busy 2-core machine); a finer '
                                 'path_sample_step is coarsened to fit', '1', 100, 20000)
    max_waypoints: int = param(1000, 'Most waypoints taken from /waypoints or waypoints_ned; a '
                               'longer /waypoints is refused before it is deserialized', '1',
                               2, MAX_WAYPOINTS_LIMIT)
    frame_id: str = param('map', 'World frame of /path and /path_reference (ENU)')
    speed_through_water_timeout: float = param(
        1.0, 'A /speed_through_water older than this (sim time) is not used: the observer '
        'assumes assumed_speed_through_water', 's', 0.0, 3600.0, low_open=True)
    odom_reliability: str = reliability_param()
    speed_through_water_reliability: str = reliability_param(
        'the /speed_through_water subscription')
    await_goal: bool = param(False, 'Start without a route, holding the heading, and follow the '
                             'routes of /follow_path goals (and /waypoints), holding the course '
                             'between them; goals are taken even when locked (run_mission '
                             '--await-goal)')
    feedback_period: float = param(1.0, 'Sim time between two feedback messages of a '
                                   '/follow_path goal', 's', 0.0, 3600.0, low_open=True)
    goal_time_limit: float = param(0.0, 'Sim time a /follow_path goal may take before it ends '
                                   'with outcome time_limit (0: no limit)', 's', 0.0, 1e7)

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)
