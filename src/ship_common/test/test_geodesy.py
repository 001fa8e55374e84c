"""ship_common.geodesy: WGS 84 geodetic <-> local NED, against hand-derived values."""

import math

import pytest

from ship_common.geodesy import (Datum, geodetic_to_ned, gnss_from_state, ned_to_geodetic,
                                 NedState, state_from_gnss, waypoints_to_geodetic,
                                 waypoints_to_ned)
from ship_common.params import ParameterError

A = 6378137.0                  # WGS 84 semi-major axis [m]
E2 = 6.69437999014e-3          # WGS 84 first eccentricity squared
HAMBURG = Datum(53.5615, 10.005, 0.0)


def radii(lat_deg):
    """Meridian (M) and prime-vertical (N) radii of curvature of WGS 84 at ``lat_deg`` [m]."""
    s2 = math.sin(math.radians(lat_deg)) ** 2
    return A * (1.0 - E2) / (1.0 - E2 * s2) ** 1.5, A / math.sqrt(1.0 - E2 * s2)


def test_a_small_step_is_the_radii_of_curvature_times_the_angle():
    # 1e-4 deg (about 11 m): north = M dphi, east = N cos(phi) dlambda; the curvature terms
    # left out are (11 m)^2 / 2R = 1e-5 m in down and below 1e-6 m in north and east.
    m, n = radii(HAMBURG.datum_lat_deg)
    d = math.radians(1e-4)
    north, east, down = geodetic_to_ned(53.5616, 10.005, 0.0, HAMBURG)
    assert north == pytest.approx(m * d, abs=1e-5) and abs(east) < 1e-6
    north, east, down = geodetic_to_ned(53.5615, 10.0051, 0.0, HAMBURG)
    assert east == pytest.approx(n * math.cos(math.radians(53.5615)) * d, abs=1e-5)
    assert abs(north) < 1e-4


@pytest.mark.parametrize('north,east,down', [(10000.0, 0.0, 0.0), (0.0, -10000.0, 0.0),
                                             (7071.0, 7071.0, 5.0), (0.0, 0.0, 0.0)])
def test_round_trip_over_10_km_is_within_a_micrometre(north, east, down):
    lat, lon, alt = ned_to_geodetic(north, east, down, HAMBURG)
    back = geodetic_to_ned(lat, lon, alt, HAMBURG)
    assert max(abs(a - b) for a, b in zip(back, (north, east, down))) < 1e-6


def test_the_surface_drops_below_the_tangent_plane():
    # 10 km north: the ellipsoid lies r^2 / 2M below the plane (7.8 m at this latitude).
    m, _ = radii(53.6)
    lat, lon, alt = ned_to_geodetic(10000.0, 0.0, 0.0, HAMBURG)
    assert alt == pytest.approx(1e8 / (2.0 * m), rel=2e-3)


def test_a_flat_earth_shortcut_is_metres_off_at_10_km():
    # Metres per degree of the equatorial radius (times cos(lat) east): the shortcut the
    # module does not take is 24 m off 10 km east of the datum.
    lat, lon, _ = ned_to_geodetic(0.0, 10000.0, 0.0, HAMBURG)
    east = math.radians(lon - HAMBURG.datum_lon_deg) * A * math.cos(math.radians(53.5615))
    north = math.radians(lat - HAMBURG.datum_lat_deg) * A
    assert math.hypot(north, east - 10000.0) > 20.0


def test_waypoints_go_to_geodetic_on_the_surface_and_back():
    ned = [40.0, 20.0, 440.0, 18.0, 10000.0, -3000.0]
    geo = waypoints_to_geodetic(ned, HAMBURG)
    for i in range(0, len(geo), 2):
        _, _, alt = geodetic_to_ned(geo[i], geo[i + 1], 0.0, HAMBURG)
        north, east, _ = geodetic_to_ned(geo[i], geo[i + 1], HAMBURG.datum_alt_m, HAMBURG)
        assert (north, east) == pytest.approx((ned[i], ned[i + 1]), abs=1e-6)
    assert waypoints_to_ned(geo, HAMBURG) == pytest.approx(ned, abs=1e-6)


@pytest.mark.parametrize('flat,why', [([53.5], 'pairs'), ([91.0, 10.0], 'latitude'),
                                      ([53.5, 181.0], 'longitude'),
                                      ([53.5, float('nan')], 'longitude'),
                                      ([True, 10.0], 'latitude')])
def test_bad_geodetic_waypoints_are_refused_naming_the_point(flat, why):
    with pytest.raises(ParameterError) as exc:
        waypoints_to_ned(flat, HAMBURG)
    assert why in str(exc.value) and exc.value.name.startswith('waypoints_geodetic')


def test_a_datum_out_of_range_is_refused():
    with pytest.raises(ParameterError):
        Datum(95.0, 0.0)
    with pytest.raises(ParameterError):
        Datum(0.0, -200.0)


def test_gnss_of_a_state_reads_back_as_the_state():
    # Heading 30 deg (NED), surge 1, sway 0.2 to starboard, yaw rate 0.01 clockwise.
    st = NedState(120.0, -35.0, math.radians(30.0), 1.0, 0.2, 0.01)
    g = gnss_from_state(st, HAMBURG)
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    assert g.v_north == pytest.approx(1.0 * c - 0.2 * s)      # Fossen eq. 2.101
    assert g.v_east == pytest.approx(1.0 * s + 0.2 * c)
    assert g.yaw_enu == pytest.approx(math.radians(60.0)) and g.wz == -0.01
    back = state_from_gnss(g, HAMBURG)
    assert back == pytest.approx(tuple(st), abs=1e-8)
