"""manoeuvring_report: the KVLCC2's turning against shipmmg, the criteria, the JSON."""

import json
import math

import numpy as np
import pytest

from ship_lab import manoeuvring_report as mr
from ship_sim.plants import make_plant
from ship_sim.ship_file import hull_of, load_ship


def test_overshoot_limits_are_msc137():
    """MSC.137(76) 5.3.3: 10 / 20 deg and 5 + L/(2V) between; second 25 / 40 / 17.5 + 0.75 L/V."""
    assert mr.overshoot_limits(9.99) == (10.0, 25.0)
    assert mr.overshoot_limits(30.0) == (20.0, 40.0)
    assert mr.overshoot_limits(20.0) == (15.0, 32.5)


def _shipmmg_turning(speed: float) -> tuple[float, float]:
    """Advance and tactical diameter [L] of shipmmg's MMG 3-DOF with the file's coefficients."""
    mmg = pytest.importorskip('shipmmg.mmg_3dof')
    ship = load_ship('kvlcc2')
    h = hull_of(ship)
    p = mr.ship_params(ship, speed, 'kvlcc2')
    plant = make_plant(p, p.u0)
    L, n = plant.L, plant.shaft_speed_for(speed)
    rho = 1025.0
    qm = 0.5 * rho * L * L * plant.d
    m = h.mass * qm
    t = np.linspace(0.0, 120.0, 12001)
    delta = np.minimum(p.rudder_rate_limit * t, math.radians(35.0))
    sol = mmg.simulate(
        L_pp=L, B=plant.B, d=plant.d, x_G=plant.xg, D_p=plant.D, m=m, I_zG=m * (0.25 * L) ** 2,
        A_R=plant.A_R, η=plant.eta, m_x=h.mx * qm, m_y=h.my * qm, J_z=0.011 * qm * L * L,
        f_α=h.f_alpha, ϵ=h.eps_r, t_R=h.t_r, x_R=h.xr * L, a_H=h.a_h, x_H=h.xh * L,
        γ_R_minus=h.gamma_pos, γ_R_plus=h.gamma_neg, l_R=h.lr, κ=h.kappa, t_P=h.t_p,
        w_P0=h.w_p0, x_P=h.xp, k_0=h.kt[0], k_1=h.kt[1], k_2=h.kt[2], R_0_dash=-h.x_0f,
        X_vv_dash=h.x_vv, X_vr_dash=h.x_vr, X_rr_dash=h.x_rr, X_vvvv_dash=h.x_vvvv,
        Y_v_dash=h.y_v, Y_r_dash=h.y_r, Y_vvv_dash=h.y_vvv, Y_vvr_dash=h.y_vvr,
        Y_vrr_dash=h.y_vrr, Y_rrr_dash=h.y_rrr, N_v_dash=h.n_v, N_r_dash=h.n_r,
        N_vvv_dash=h.n_vvv, N_vvr_dash=h.n_vvr, N_vrr_dash=h.n_vrr, N_rrr_dash=h.n_rrr,
        time_list=t, δ_list=delta, nps_list=np.full_like(t, n), u0=speed, t_eval=t,
        rtol=1e-8, atol=1e-10)
    _, _, _, x, y, psi, _, _ = sol.y
    adv = mr.crossing(psi, math.pi / 2.0, x)[0] / L
    td = mr.crossing(psi, math.pi, y)[0] / L
    return adv, td


def test_kvlcc2_turning_matches_shipmmg():
    """Starboard 35 deg at 1.179 m/s: advance and tactical diameter within 10 % of shipmmg."""
    ref_adv, ref_td = _shipmmg_turning(1.179)
    ship = load_ship('kvlcc2')
    p = mr.ship_params(ship, 1.179, 'kvlcc2')
    ours = mr.turning(p, make_plant(p, p.u0).L, 1)
    assert ours['advance_L'] == pytest.approx(ref_adv, rel=0.10)
    assert ours['tactical_diameter_L'] == pytest.approx(ref_td, rel=0.10)


def test_cli_writes_the_json(tmp_path):
    """--json OUT has the keys the docs promise, with a verdict per criterion."""
    out = tmp_path / 'r.json'
    assert mr.main(['--ship', 'kvlcc2', '--speed', '1.179', '--json', str(out),
                    '--out', str(tmp_path / 'out')]) == 0
    js = json.loads(out.read_text())
    assert js['ship']['lpp_m'] == pytest.approx(7.0)
    assert js['speed_m_s'] == 1.179
    for key in ('turning_35_starboard', 'turning_35_port'):
        assert js[key]['advance_L'] > 0 and js[key]['tactical_diameter_L'] > 0
    assert js['zigzag_10_starboard']['second_overshoot_deg'] is not None
    assert js['zigzag_20_starboard']['first_overshoot_deg'] is not None
    for c in js['imo'].values():
        assert set(c) >= {'value', 'limit', 'pass'}
    assert js['imo']['stopping']['pass'] is None
    assert (tmp_path / 'out' / 'report.html').is_file()


def test_zigzag_overshoot_is_beyond_the_switching_heading():
    """First overshoot = peak after the first reversal minus A (a hand check on the series)."""
    ship = load_ship('esso_osaka_mmg')
    p = mr.ship_params(ship, 0.41)
    z = mr.zigzag(p, 3.25, 10.0)
    s = z['_series']
    t1, t2 = z['reversals_s'][:2]
    w = (s['t'] >= t1) & (s['t'] <= t2)
    assert z['first_overshoot_deg'] == pytest.approx(np.degrees(s['psi'][w]).max() - 10.0)
    assert z['first_overshoot_deg'] > 0.0 and z['period_s'] > z['time_to_first_reversal_s']
