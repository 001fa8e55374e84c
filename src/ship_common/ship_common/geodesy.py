"""
Geodetic <-> local NED at a datum (pure: no rclpy): the suite's one home of geodesy.

A vessel's GNSS gives latitude, longitude and height on the WGS 84 ellipsoid; mission files may
give waypoints the same way. The suite works in local metres: NED (north, east, down) about a
datum, the origin of ``map``. The conversion is pymap3d's (geodetic -> ECEF -> local NED on WGS
84, and back), exact to about 1e-9 m over 10 km; a flat-earth shortcut (metres per degree at the
datum) is tens of metres off there, so it is not used anywhere.

Scenario keys (shared section ``/**``, read by ship_sim and navsat_adapter; see
:class:`Datum`): ``datum_lat_deg``, ``datum_lon_deg`` (both or neither), ``datum_alt_m``; the
waypoint manager's ``waypoints_geodetic: [lat, lon, ...]`` [deg] is turned into
``waypoints_ned`` once, when the scenario is loaded (ship_mission.suite_config).
"""

import math
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import pymap3d

from ship_common.frames import body_to_ned, psi_ned_from_yaw_enu, yaw_enu_from_psi_ned
from ship_common.params import ParameterError, param, validate_fields

#: The datum's scenario keys (``datum_alt_m`` may be left out: 0, the ellipsoid).
DATUM_KEYS = ('datum_lat_deg', 'datum_lon_deg', 'datum_alt_m')
#: The waypoint manager's key of waypoints as latitude/longitude pairs [deg].
GEODETIC_WAYPOINTS_KEY = 'waypoints_geodetic'


@dataclass(frozen=True)
class Datum:
    """Origin of ``map``: a point on (or above) the WGS 84 ellipsoid."""

    datum_lat_deg: float = param(0.0, 'Latitude of the origin of map (WGS 84; both it and '
                                 'datum_lon_deg, or neither)', 'deg', -90.0, 90.0)
    datum_lon_deg: float = param(0.0, 'Longitude of the origin of map (WGS 84, east '
                                 'positive)', 'deg', -180.0, 180.0)
    datum_alt_m: float = param(0.0, 'Height of the origin of map above the WGS 84 ellipsoid',
                               'm', -1e4, 1e5)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)


def geodetic_to_ned(lat_deg: float, lon_deg: float, alt_m: float,
                    datum: Datum) -> tuple[float, float, float]:
    """Return (north, east, down) [m] of a WGS 84 point about ``datum``."""
    n, e, d = pymap3d.geodetic2ned(lat_deg, lon_deg, alt_m, datum.datum_lat_deg,
                                   datum.datum_lon_deg, datum.datum_alt_m)
    return float(n), float(e), float(d)


def ned_to_geodetic(north: float, east: float, down: float,
                    datum: Datum) -> tuple[float, float, float]:
    """Return (latitude [deg], longitude [deg], height [m]) of a local NED point [m]."""
    lat, lon, alt = pymap3d.ned2geodetic(north, east, down, datum.datum_lat_deg,
                                         datum.datum_lon_deg, datum.datum_alt_m)
    return float(lat), float(lon), float(alt)


def check_lat_lon(lat_deg: float, lon_deg: float, name: str) -> None:
    """Refuse a latitude outside [-90, 90] deg or a longitude outside [-180, 180] deg."""
    for value, low, high, what in ((lat_deg, -90.0, 90.0, 'latitude'),
                                   (lon_deg, -180.0, 180.0, 'longitude')):
        if not (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value) and low <= value <= high):
            raise ParameterError(name, '%s %r is not a number in [%g, %g] deg'
                                 % (what, value, low, high))


def waypoints_to_ned(flat: Sequence[float], datum: Datum,
                     name: str = GEODETIC_WAYPOINTS_KEY) -> list[float]:
    """
    Turn ``[lat, lon, lat, lon, ...]`` [deg] into ``[north, east, ...]`` [m] about ``datum``.

    The points are taken at the datum's height (a route lies on the sea surface). Refuses an
    odd count and a latitude or longitude out of range, naming the point.
    """
    values = list(flat)
    if len(values) % 2:
        raise ParameterError(name, 'needs (latitude, longitude) pairs: %d values given'
                             % len(values))
    out: list[float] = []
    for i in range(0, len(values), 2):
        lat, lon = values[i], values[i + 1]
        check_lat_lon(lat, lon, '%s[%d]' % (name, i // 2))
        n, e, _ = geodetic_to_ned(float(lat), float(lon), datum.datum_alt_m, datum)
        out += [n, e]
    return out


def waypoints_to_geodetic(flat: Sequence[float], datum: Datum) -> list[float]:
    """
    Turn ``[north, east, ...]`` [m] into ``[lat, lon, ...]`` [deg] at the datum's height.

    The inverse of :func:`waypoints_to_ned`: the point on the surface at the datum's height
    whose north and east are the given ones (the tangent plane's ``down`` found by iteration:
    the surface drops below the plane by about r^2 / 2R, 7.8 m at 10 km).
    """
    out: list[float] = []
    for i in range(0, len(flat) - 1, 2):
        down = 0.0
        for _ in range(3):
            lat, lon, alt = ned_to_geodetic(flat[i], flat[i + 1], down, datum)
            down += alt - datum.datum_alt_m
        out += [lat, lon]
    return out


class GnssSample(NamedTuple):
    """
    What a vessel's GNSS gives at one instant, as its drivers publish it.

    ``sensor_msgs/NavSatFix`` (latitude, longitude, height), a GNSS compass's heading as the
    orientation of a ``sensor_msgs/Imu`` (ENU yaw, with the yaw rate about z up), and the
    receiver's velocity over ground in ENU (``geometry_msgs/TwistWithCovarianceStamped``, as
    ``fix_velocity``). Every field a float.
    """

    lat_deg: float    #: latitude [deg] (WGS 84)
    lon_deg: float    #: longitude [deg]
    alt_m: float      #: height above the ellipsoid [m]
    yaw_enu: float    #: heading as ENU yaw, counter-clockwise from East [rad]
    wz: float         #: yaw rate about z up [rad/s]
    v_east: float     #: velocity over ground, east [m/s]
    v_north: float    #: velocity over ground, north [m/s]


class NedState(NamedTuple):
    """The suite's odometry in NED / FRD: what ship_ros.ros_conversions.fill_odometry takes."""

    x: float      #: north [m]
    y: float      #: east [m]
    psi: float    #: heading, clockwise from North [rad]
    u: float      #: surge over ground [m/s]
    v: float      #: sway over ground [m/s], to starboard
    r: float      #: yaw rate, clockwise [rad/s]


def gnss_from_state(state: NedState, datum: Datum) -> GnssSample:
    """Return what a GNSS at the ship's reference point measures of a NED state (exactly)."""
    lat, lon, alt = ned_to_geodetic(state.x, state.y, 0.0, datum)
    v_north, v_east = body_to_ned(state.u, state.v, state.psi)
    return GnssSample(lat, lon, alt, yaw_enu_from_psi_ned(state.psi), -state.r,
                      float(v_east), float(v_north))


def state_from_gnss(sample: GnssSample, datum: Datum) -> NedState:
    """
    Return the NED state of a GNSS sample about ``datum`` (navsat_transform's job).

    Position from the fix (its height kept: the inverse of :func:`gnss_from_state` to about
    1e-9 m), heading from the compass, the velocity over ground rotated into the body axes:
    u = v_n cos psi + v_e sin psi, v = -v_n sin psi + v_e cos psi; r = -wz (z down).
    """
    x, y, _ = geodetic_to_ned(sample.lat_deg, sample.lon_deg, sample.alt_m, datum)
    psi = psi_ned_from_yaw_enu(sample.yaw_enu)
    c, s = math.cos(psi), math.sin(psi)
    return NedState(x, y, psi, sample.v_north * c + sample.v_east * s,
                    -sample.v_north * s + sample.v_east * c, -sample.wz)


__all__ = ['DATUM_KEYS', 'Datum', 'GEODETIC_WAYPOINTS_KEY', 'GnssSample', 'NedState',
           'check_lat_lon', 'geodetic_to_ned', 'gnss_from_state', 'ned_to_geodetic',
           'state_from_gnss', 'waypoints_to_geodetic', 'waypoints_to_ned']
