"""Tests of the Esso Osaka plant: speed, turning circle, variants, current, rudder servo."""

import math
from dataclasses import replace

import numpy as np
import pytest

from ship_common.params import ParameterError
from ship_sim.esso_osaka import (advance, EssoOsaka, GovernorState, initial_state,
                                 ShipParams, ShipState)
from ship_sim.identification import identify_nomoto

P = ShipParams()


def run(p, delta_c, duration, u0=0.41, n=None, dt=0.1):
    plant = EssoOsaka(p, 0.41)
    n = plant.shaft_speed_for(0.41) if n is None else n
    x = ShipState(u0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    rows = []
    for k in range(int(round(duration / dt))):
        x = plant.step(x, delta_c, n, dt)
        rows.append(((k + 1) * dt,) + tuple(x))
    return plant, np.array(rows)


def test_shaft_speed_for_0_41_is_6_42_rev_s():
    plant = EssoOsaka(P, 0.41)
    assert plant.shaft_speed_for(0.41) == pytest.approx(6.42, abs=0.01)
    assert plant.L == pytest.approx(3.25)
    assert plant.A_P == pytest.approx(0.0065, abs=1e-4)   # the paper's Table 1


def test_steady_straight_run_reaches_0_41_within_2_percent():
    # From 0.30 m/s at the shaft speed for 0.41 m/s, 600 s (~5 surge time constants).
    _, a = run(P, 0.0, 600.0, u0=0.30)
    speed = math.hypot(a[-1, 1], a[-1, 2])
    assert abs(speed - 0.41) / 0.41 < 0.02


def test_turning_circle_35_deg_within_measured_bounds():
    plant, a = run(P, math.radians(35.0), 400.0)
    psi = np.unwrap(a[:, 6])
    i90 = int(np.argmax(psi >= math.pi / 2))
    i180 = int(np.argmax(psi >= math.pi))
    advance_l = a[i90, 4] / plant.L      # the turning circle's advance, in ship lengths
    tactical = a[i180, 5] / plant.L
    assert 2.0 <= advance_l <= 3.0, advance_l
    assert 2.0 <= tactical <= 3.0, tactical
    # Positive rudder turns to starboard (clockwise, east of the start line).
    assert a[i180, 5] > 0.0 and a[-1, 3] > 0.0


def test_consistent_variant_drifts_into_a_turn_literal_does_not():
    _, lit = run(P, 0.0, 300.0)
    _, con = run(replace(P, model_variant='consistent'), 0.0, 300.0)
    assert abs(math.degrees(lit[-1, 3])) < 0.5
    assert abs(math.degrees(con[-1, 3])) > 1.0


def test_current_moves_a_drifting_ship_at_vc_over_ground():
    p = replace(P, current_speed=0.1, current_direction_deg=60.0)
    plant = EssoOsaka(p, 0.41)
    x = ShipState(0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.0)
    for _ in range(1000):
        x = plant.step(x, 0.0, 0.0, 0.1)
    beta_c = math.radians(60.0)
    assert x.x == pytest.approx(0.1 * math.cos(beta_c) * 100.0, rel=1e-6)
    assert x.y == pytest.approx(0.1 * math.sin(beta_c) * 100.0, rel=1e-6)
    u, v = plant.over_ground(x)
    assert math.hypot(u, v) == pytest.approx(0.1, rel=1e-6)


def test_rudder_servo_respects_rate_and_angle_limits():
    plant = EssoOsaka(P, 0.41)
    x = initial_state(P)
    x = plant.step(x, math.radians(90.0), 6.4, 0.5)
    assert x.delta <= P.rudder_rate_limit * 0.5 + 1e-9
    for _ in range(50):
        x = plant.step(x, math.radians(90.0), 6.4, 0.1)
    assert x.delta == pytest.approx(P.rudder_limit)


def governed(rudder_deg, duration=300.0):
    plant = EssoOsaka(P, 0.41)
    x = initial_state(replace(P, psi0_deg=0.0))
    gov = GovernorState()
    us, ns = [], []
    for _ in range(int(duration / 0.1)):
        x, gov, n = advance(plant, x, gov, math.radians(rudder_deg), 0.1)
        us.append(x.u_r)
        ns.append(n)
    return np.array(us), np.array(ns)


def test_governor_holds_speed_in_a_gentle_turn():
    us, ns = governed(5.0)
    assert np.mean(us[-500:]) == pytest.approx(0.41, abs=0.005)
    assert np.all(ns <= P.shaft_speed_max)


def test_governor_is_limited_in_a_hard_turn():
    # A 20 deg turn costs more thrust than the shaft limit gives: speed drops, n stays capped.
    us, ns = governed(20.0)
    assert ns[-1] == pytest.approx(P.shaft_speed_max)
    assert 0.30 < np.mean(us[-500:]) < 0.40


def test_identified_nomoto_model_of_the_literal_variant():
    fit = identify_nomoto(P)
    assert 0.15 < fit.K < 0.25
    assert 6.0 < fit.T < 12.0
    # The straight-course rudder bias of docs/plant.md, about 0.8 deg.
    assert 0.5 < math.degrees(-fit.b0 / fit.K) < 1.2


@pytest.mark.parametrize('kwargs, match', [
    ({'model_variant': 'other'}, 'model_variant'),
    ({'current_speed': float('nan')}, 'current_speed: must be finite'),
    ({'integration_step': 0.0}, 'integration_step'),
])
def test_bad_parameters_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        ShipParams(**kwargs)
