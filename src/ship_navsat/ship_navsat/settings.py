"""The settings of navsat_adapter (pure: no rclpy; the scenario checks read them)."""

from dataclasses import dataclass

from ship_common.params import param, validate_fields

#: How a fix finds its heading and velocity (ship_navsat.assembler).
PAIRINGS = ('exact', 'latest')


@dataclass(frozen=True)
class NavsatSettings:
    """Settings of navsat_adapter (its datum: ship_common.geodesy.Datum, from ``/**``)."""

    pairing: str = param(
        'exact', 'How a fix finds its heading and velocity: exact (the three of the same '
        'stamp, as the sim and drivers stamping with the fix time publish them; lockstep '
        'needs it) or latest (the newest of each no older than max_age before the fix)',
        choices=PAIRINGS, read_only=True)
    max_age: float = param(0.5, 'pairing latest: oldest heading or velocity a fix is '
                           'combined with (older: the fix is dropped and counted)', 's', 0.0,
                           60.0, low_open=True)
    frame_id: str = param('map', 'World frame of the /odom it publishes (ENU at the datum)')
    child_frame_id: str = param('base_link', 'Body frame of its /odom twist (FLU)')

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)
