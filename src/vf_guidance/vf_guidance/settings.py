"""The node-level settings of vf_guidance (pure: no rclpy; the scenario checks read them)."""

from dataclasses import dataclass

from ship_common.node_settings import reliability_param
from ship_common.params import param, validate_fields


@dataclass(frozen=True)
class GuidanceNodeSettings:
    """Node-level settings of vf_guidance."""

    odom_timeout: float = param(1.0, 'Odometry older than this (sim time) is stale', 's',
                                0.0, 3600.0, low_open=True)
    max_step: float = param(1.0, 'Longest accepted step between odometry stamps (10 control '
                            'periods of 0.1 s, the default odom_timeout: a longer gap means '
                            'the odometry went stale in between); odometry stamped further '
                            'ahead, or going backwards, is dropped', 's', 0.0, 3600.0,
                            low_open=True)
    odom_reliability: str = reliability_param()
    change_ramp_time: float = param(
        10.0, 'A run-time change of the law or its parameters ramps the heading command from '
        "the old set-up's to the new one's over this sim time (vf_guidance.transition; 0: at "
        'once, a step)', 's', 0.0, 3600.0)

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)
