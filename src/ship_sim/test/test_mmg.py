"""Tests of the MMG plant (ship_sim.mmg): closed-form integrals, balance, turns, batches."""

import math
from dataclasses import replace

import numpy as np
import pytest

from ship_common.xp import ARRAY, SCALAR
from ship_sim.esso_osaka import advance, EssoOsaka, GovernorState, ShipParams, ShipState
from ship_sim.mmg import cross_flow_n, cross_flow_y, MmgEssoOsaka
from ship_sim.plants import make_plant

P = ShipParams(model_variant='mmg')


@pytest.mark.parametrize('a, b, want_y, want_n', [
    # No sign change: sign(a) (a^2 + b^2/12) and |a| b / 6.
    (0.3, 0.2, 0.09 + 0.04 / 12.0, 0.3 * 0.2 / 6.0),
    (-0.4, -0.1, -(0.16 + 0.01 / 12.0), 0.4 * -0.1 / 6.0),
    # Pure rotation: int |x| x dx = 0, int |x| x^2 dx = 2 (1/2)^4 / 4.
    (0.0, 1.0, 0.0, 0.03125),
    (0.0, 0.0, 0.0, 0.0),
    # A sign change at x = -a/b = 1/4: [s^2 |s| / 3b] and [s^3|s|/4 - a s^2|s|/3] / b^2.
    (-0.1, 0.4, (0.1 ** 3 - 0.3 ** 3) / 1.2,
     ((0.1 ** 4 / 4 + 0.1 * 0.1 ** 3 / 3) - (-0.3 ** 4 / 4 + 0.1 * 0.3 ** 3 / 3)) / 0.16),
])
def test_cross_flow_integrals_in_closed_form(a, b, want_y, want_n):
    assert cross_flow_y(a, b, SCALAR) == pytest.approx(want_y, abs=1e-15)
    assert cross_flow_n(a, b, SCALAR) == pytest.approx(want_n, abs=1e-15)
    x = np.linspace(-0.5, 0.5, 400001)
    f = np.abs(a + b * x) * (a + b * x)
    assert cross_flow_y(a, b, SCALAR) == pytest.approx(np.trapezoid(f, x), abs=1e-9)
    assert cross_flow_n(a, b, SCALAR) == pytest.approx(np.trapezoid(f * x, x), abs=1e-9)


def test_make_plant_picks_the_variant_and_scales_to_3_25_m():
    plant = make_plant(P, 0.41)
    assert isinstance(plant, MmgEssoOsaka)
    assert type(make_plant(ShipParams(), 0.41)) is EssoOsaka
    assert plant.L == pytest.approx(3.25)
    # Froude similarity from the 3.0 m model: D = 0.084 m * 3.25 / 3.0, m = 244.6 kg (1.0833^3,
    # sea water on fresh).
    assert plant.D == pytest.approx(0.091)
    assert plant.m == pytest.approx(244.6 * (3.25 / 3.0) ** 3 * 1025.0 / 998.0, rel=1e-3)


def test_shaft_speed_for_balances_resistance_and_thrust():
    plant = make_plant(P, 0.41)
    for u in (0.2, 0.41, 0.6):
        n = plant.shaft_speed_for(u)
        X, Y, N = plant.forces(u, 0.0, 0.0, 0.0, n)
        assert abs(X) < 1e-12 and abs(Y) < 1e-12 and abs(N) < 1e-12
    # Froude: 0.403 m/s on 3.25 m is 0.387 m/s on the 3.0 m model; its n scales by sqrt(1.083).
    assert plant.shaft_speed_for(0.41) == pytest.approx(9.53, abs=0.01)


def test_positive_rudder_turns_to_starboard_and_slows_down():
    plant = make_plant(P, 0.41)
    n = plant.shaft_speed_for(0.41)
    x = ShipState(0.41, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(3000):
        x = plant.step(x, math.radians(35.0), n, 0.1)
    # Steady turn to starboard at 1.9-2.8 deg/s, 34-62 % of the approach speed: the 35-deg
    # turns of the 3.0 m model in FRT-DS-ESSO (Froude-scaled, docs/plant_validation.md).
    assert 1.9 < math.degrees(x.r) < 2.8
    assert 0.34 < math.hypot(x.u_r, x.v_r) / 0.41 < 0.62
    assert x.v_r < 0.0     # the bow points into the circle: drift to port at midship


@pytest.mark.parametrize('factor', [1.0, 0.4])
def test_one_ship_and_a_fleet_give_the_same_steps(factor):
    p = replace(P, mmg_crossflow_yaw_factor=factor)
    vc = np.array([0.0, 0.1, 0.3])
    bc = np.array([0.0, 1.0, -2.0])
    fleet = make_plant(p, 0.41, current=(vc, bc))
    xs = ShipState(np.full(3, 0.41), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3),
                   np.array([0.0, 0.5, -1.0]), np.zeros(3))
    singles = [make_plant(p, 0.41, current=(float(vc[i]), float(bc[i]))) for i in range(3)]
    ones = [ShipState(*(float(c[i]) for c in xs)) for i in range(3)]
    gov = GovernorState(np.zeros(3))
    govs = [GovernorState() for _ in range(3)]
    for k in range(200):
        cmd = math.radians(20.0) * (1 if (k // 50) % 2 == 0 else -1)
        xs, gov, _ = advance(fleet, xs, gov, np.full(3, cmd), 0.2)
        for i in range(3):
            ones[i], govs[i], _ = advance(singles[i], ones[i], govs[i], cmd, 0.2)
    for i in range(3):
        np.testing.assert_allclose([c[i] for c in xs], list(ones[i]), rtol=0.0, atol=1e-12)
    assert ARRAY is not SCALAR


def test_governor_holds_the_desired_speed_on_the_mmg_plant():
    p = replace(P, desired_speed=0.41)
    plant = make_plant(p, 0.41)
    x = ShipState(0.30, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    gov = GovernorState()
    for _ in range(3000):
        x, gov, n = advance(plant, x, gov, 0.0, 0.1)
    assert x.u_r == pytest.approx(0.41, abs=1e-4)
    assert n == pytest.approx(plant.shaft_speed_for(0.41), abs=1e-3)


def test_crossflow_yaw_factor_changes_only_the_sway_cross_flow_in_yaw():
    one = make_plant(P, 0.41)
    low = make_plant(replace(P, mmg_crossflow_yaw_factor=0.4), 0.41)
    assert P.mmg_crossflow_yaw_factor == 1.0 and one.c_ry == 2.217   # as published
    u, v, r, n = 0.3, -0.08, 0.03, 9.5
    # Pure drift (r = 0): the same forces to the last bit.
    assert low.forces(u, v, 0.0, 0.2, n) == one.forces(u, v, 0.0, 0.2, n)
    # Turning: X and N unchanged, Y by rho/2 L d C_D [int(C_rY) - int(0.4 C_rY)].
    x1, y1, n1 = one.forces(u, v, r, -0.5, n)
    x4, y4, n4 = low.forces(u, v, r, -0.5, n)
    assert (x4, n4) == (x1, n1)
    rl = r * one.L
    want = one.q_f * 0.9665 * (cross_flow_y(v, 2.217 * rl, SCALAR)
                               - cross_flow_y(v, 0.4 * 2.217 * rl, SCALAR))
    assert y4 - y1 == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize('factor, rate_deg_s, speed_ratio, drift', [
    # Pinned (deterministic): 35 deg from 0.41 m/s at its shaft speed, 300 s.
    (1.0, 2.208851360549376, 0.47762460166607756, -0.1695722410602903),
    # The correction: more drift (v/U; the 35-deg tests: -0.29 to -0.40), more speed loss.
    (0.4, 2.177512072608444, 0.361577753520666, -0.2972827560078612),
])
def test_steady_35_deg_turn_with_and_without_the_correction(factor, rate_deg_s, speed_ratio,
                                                            drift):
    plant = make_plant(replace(P, mmg_crossflow_yaw_factor=factor), 0.41)
    n = plant.shaft_speed_for(0.41)
    x = ShipState(0.41, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(3000):
        x = plant.step(x, math.radians(35.0), n, 0.1)
    U = math.hypot(x.u_r, x.v_r)
    assert math.degrees(x.r) == pytest.approx(rate_deg_s, abs=1e-9)
    assert U / 0.41 == pytest.approx(speed_ratio, abs=1e-9)
    assert x.v_r / U == pytest.approx(drift, abs=1e-9)
