"""The node-level settings of heading_autopilot (pure: no rclpy; the scenario checks read them)."""

from dataclasses import dataclass

from ship_common.node_settings import reliability_param
from ship_common.params import param, validate_fields


@dataclass(frozen=True)
class AutopilotNodeSettings:
    """Node-level settings of heading_autopilot."""

    input_timeout: float = param(1.0, 'Inputs older than this (sim time) are stale', 's',
                                 0.0, 3600.0, low_open=True)
    safe_output_period: float = param(0.1, 'Wall-clock period of the safe-output check', 's',
                                      0.0, 10.0, low_open=True, read_only=True)
    max_step: float = param(0.5, 'Longest accepted step between odometry stamps (5 control '
                            'periods of 0.1 s); a longer step or a stamp going backwards '
                            'restarts the controller and holds the rudder amidships', 's',
                            0.0, 3600.0, low_open=True)
    odom_reliability: str = reliability_param()

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)
