"""The node-level settings of ship_sim (pure: no rclpy; the scenario checks read them)."""

from dataclasses import dataclass

from ship_common.params import param, validate_fields


@dataclass(frozen=True)
class SimNodeSettings:
    """Node-level settings of ship_sim."""

    # mode, real_time_factor and control_period set the stepping timer and the time base at
    # start-up: read-only (a run-time change would be accepted and ignored, or stall the run).
    mode: str = param('lockstep', 'Time mode: lockstep or realtime',
                      choices=('lockstep', 'realtime'), read_only=True)
    real_time_factor: float = param(1.0, 'Realtime mode: sim seconds per wall second', '1',
                                    0.0, 1000.0, low_open=True, read_only=True)
    control_period: float = param(0.1, 'Control period: the sim publishes a state each period',
                                  's', 0.0, 10.0, low_open=True, read_only=True)
    clock_publish_period: float = param(
        1.0, 'Sim time between two /clock messages (0: with every state); message stamps '
        'carry the time of the data', 's', 0.0, 3600.0)
    lockstep_timeout: float = param(2.0, 'Lockstep: wall time to wait for /rudder_cmd', 's',
                                    0.0, 3600.0, low_open=True)
    lockstep_min_subscribers: int = param(3, 'Lockstep: /odom subscribers to wait for before '
                                          'the first state', '1', 0, 100)
    start_delay: float = param(0.5, 'Wall time between the graph being ready and the first '
                               'state (lets the rest of the chain connect)', 's', 0.0, 60.0)
    wait_for_recorder: bool = param(False, 'Lockstep: also wait for /recorder_ready before '
                                    'the first state (run_mission sets it when recording)')
    time_limit: float = param(
        0.0, 'Sim time at which the sim halts, at the first state published at or after it '
        '(0: never); run_mission sets the mission time limit, so that the run ends at the '
        'state the in-process runner ends at', 's', 0.0, 1e9)
    halt_on_mission_complete: bool = param(True, 'Stop stepping once /mission_complete is '
                                           'true or /mission_failed not empty, so a recording '
                                           'ends at the final state')
    frame_id: str = param('map', 'World frame of /odom (ENU)')
    child_frame_id: str = param('base_link', 'Body frame of /odom twist (FLU)')
    publish_fix: bool = param(
        False, 'Publish the GNSS (fix, heading, fix_velocity at the datum of /**) instead of '
        '/odom: a navsat_adapter then makes /odom, as on a vessel (run_mission starts it)',
        read_only=True)
    sensor_reliability: str = param(
        'reliable', 'Reliability of the /odom and /speed_through_water publishers: reliable, or '
        'best_effort as a sensor driver with sensor-data QoS publishes (REP 2003)',
        choices=('reliable', 'best_effort'), read_only=True)

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)
