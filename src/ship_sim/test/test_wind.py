"""The wind force (ship_sim.wind): Blendermann's tanker coefficients by hand, off by default."""

import math

import numpy as np
import pytest
from ship_sim.esso_osaka import initial_state, ShipParams, ShipState
from ship_sim.plants import make_plant
from ship_sim.wind import (A_F_L2, A_L_L2, CD_T, DELTA_W, RHO_AIR, wind_force,
                           wind_velocity_ned)

L = 3.25


def test_head_beam_and_quartering_wind_by_hand():
    q = 0.5 * RHO_AIR * 4.0                     # 2 m/s on a ship at rest
    a_f, a_l = A_F_L2 * L * L, A_L_L2 * L * L
    # From ahead (heading north, wind from north): drag aft only.
    X, Y, N = wind_force(0.0, 0.0, 0.0, wind_velocity_ned(2.0, 0.0), L)
    assert X == pytest.approx(-q * a_f * 0.90, rel=1e-12) and abs(Y) < 1e-12
    assert abs(N) < 1e-12
    # From starboard (wind from east): pushed to port, centre of effort at midship.
    X, Y, N = wind_force(0.0, 0.0, 0.0, wind_velocity_ned(2.0, math.pi / 2), L)
    assert Y == pytest.approx(-q * a_l * CD_T, rel=1e-12) and abs(X) < 1e-9
    assert abs(N) < 1e-9
    # From 45 deg on the starboard bow: Blendermann's denominator, lever 0.18 pi/4 L forward.
    X, Y, N = wind_force(0.0, 0.0, 0.0, wind_velocity_ned(2.0, math.pi / 4), L)
    den = 1.0 - 0.5 * DELTA_W * (1.0 - 0.90 * a_f / (a_l * CD_T))
    assert X == pytest.approx(-q * a_f * 0.90 * math.sqrt(0.5) / den, rel=1e-12)
    assert Y == pytest.approx(-q * a_l * CD_T * math.sqrt(0.5) / den, rel=1e-12)
    assert N == pytest.approx(Y * L * 0.18 * math.pi / 4, rel=1e-12)
    # From astern: the astern drag coefficient pushes ahead.
    X, _, _ = wind_force(0.0, 0.0, 0.0, wind_velocity_ned(2.0, math.pi), L)
    assert X == pytest.approx(q * a_f * 0.55, rel=1e-12)
    # A ship running at the wind's speed before it feels no wind.
    still = wind_force(2.0, 0.0, 0.0, wind_velocity_ned(2.0, math.pi), L)
    assert max(abs(f) for f in still) < 1e-20


def test_one_ship_and_a_fleet_agree():
    u = np.array([0.4, 0.3, 0.0])
    v = np.array([0.01, -0.02, 0.0])
    psi = np.array([0.3, -2.0, 1.0])
    speed, frm = np.array([1.0, 3.0, 0.5]), np.array([0.2, 2.5, -1.0])
    arr = wind_force(u, v, psi, wind_velocity_ned(speed, frm), L)
    for i in range(3):
        one = wind_force(float(u[i]), float(v[i]), float(psi[i]),
                         wind_velocity_ned(float(speed[i]), float(frm[i])), L)
        for a, b in zip(arr, one):
            assert a[i] == pytest.approx(b, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize('variant', ['literal', 'mmg'])
def test_off_by_default_and_a_beam_wind_drifts_the_ship_to_leeward(variant):
    p = ShipParams(model_variant=variant)
    calm = make_plant(p, 0.41)
    assert calm.wind_ned is None
    windy = make_plant(ShipParams(model_variant=variant, wind_speed=3.0,
                                  wind_direction_deg=116.0), 0.41)   # from starboard
    x0 = initial_state(p)
    n = calm.shaft_speed_for(0.41)
    a, b = x0, x0
    for _ in range(100):
        a = calm.step(a, 0.0, n, 0.1)
        b = windy.step(b, 0.0, n, 0.1)
    assert b.v_r < a.v_r - 1e-4          # pushed to port
    windy.set_wind(0.0, 0.0, on=False)
    assert windy.step(x0, 0.0, n, 0.1) == calm.step(x0, 0.0, n, 0.1)


@pytest.mark.parametrize('variant', ['literal', 'consistent'])
def test_thrust_factor_balances_at_its_shaft_speed_and_one_is_the_source_table(variant):
    base = ShipParams(model_variant=variant)
    ref = make_plant(base, 0.41)
    same = make_plant(ShipParams(model_variant=variant, thrust_factor=1.0), 0.41)
    assert same.shaft_speed_for(0.41) == ref.shaft_speed_for(0.41) and same.c0 == ref.c0
    low = make_plant(ShipParams(model_variant=variant, thrust_factor=0.39), 0.41)
    n = low.shaft_speed_for(0.41)
    assert n > 1.4 * ref.shaft_speed_for(0.41)
    X, _, _ = low.forces(0.41, 0.0, 0.0, 0.0, n)
    assert abs(X) < 1e-9
    # Thrust and slipstream loading scale together: the same thrust gives the same inflow.
    assert low.induced_velocity(0.41, n) == pytest.approx(
        ref.induced_velocity(0.41, n * math.sqrt(0.39)), rel=1e-12)


@pytest.mark.parametrize('variant', ['literal', 'mmg'])
def test_a_fleet_in_the_wind_steps_like_each_ship_alone(variant):
    p = ShipParams(model_variant=variant, wind_speed=2.0, wind_direction_deg=-40.0,
                   current_speed=0.1, current_direction_deg=30.0)
    plant = make_plant(p, 0.41)
    xs = [ShipState(0.41, 0.01, 0.002, 0.0, 0.0, 0.3, 0.1),
          ShipState(0.30, -0.02, -0.004, 5.0, -3.0, -2.0, -0.2)]
    fleet = ShipState(*(np.array(c) for c in zip(*xs)))
    n = np.array([9.0, 7.0])
    cmd = np.array([0.3, -0.1])
    for _ in range(20):
        fleet = plant.step(fleet, cmd, n, 0.1)
        xs = [plant.step(x, float(c), float(k), 0.1) for x, c, k in zip(xs, cmd, n)]
    for i, x in enumerate(xs):
        for a, b in zip(fleet, x):
            assert a[i] == pytest.approx(b, rel=1e-9, abs=1e-12)
