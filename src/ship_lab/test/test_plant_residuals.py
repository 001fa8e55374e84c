"""plant_residuals: the MMG plant's own records balance its equations; the other factor not."""

import json
import math

import pytest

from ship_lab.plant_residuals import analyse, main
from ship_lab.validate_plant import CSV_COLUMNS
from ship_sim.esso_osaka import ShipParams, ShipState
from ship_sim.plants import make_plant

L = 3.25        # the plant's length at the default scale: records in it need no scaling


def own_turn(path, factor, hold_s=250.0, dt=0.1):
    """A 35-deg turn of the MMG plant with ``mmg_crossflow_yaw_factor`` = factor, as a record."""
    plant = make_plant(ShipParams(model_variant='mmg', mmg_crossflow_yaw_factor=factor), 0.41)
    n = plant.shaft_speed_for(0.41)
    x = ShipState(0.41, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    with open(path, 'w', encoding='utf-8') as f:
        f.write(','.join(CSV_COLUMNS) + '\n')
        for k in range(int(round((hold_s + 5.0) / dt)) + 1):
            t = k * dt
            cmd = math.radians(35.0) if 0.1 <= t <= 0.1 + hold_s else 0.0
            row = (t, x.x, x.y, x.u_r, x.v_r, x.psi, x.r, n, cmd)
            f.write(','.join(repr(float(v)) for v in row) + '\n')
            x = plant.step(x, cmd, n, dt)
    return str(path)


def test_the_plant_s_own_turn_leaves_no_steady_residual_and_the_other_factor_does(tmp_path):
    path = own_turn(tmp_path / 'turn_04.csv', 0.4)
    own = analyse(path, ShipParams(mmg_crossflow_yaw_factor=0.4), model_length=L)
    assert own['kind'] == 'turn' and own['missing'] == {}
    v = own['values']
    # Steady: the accelerations vanish and the forces balance (to the smoothing's error).
    for key in ('steady_e_x', 'steady_e_y', 'steady_e_n'):
        assert abs(v[key]) < 1e-4, key
    assert v['rms_e_y'] < 1e-3 and v['rms_e_n'] < 1e-3
    assert v['steady_drift'] == pytest.approx(-0.297, abs=0.01)   # as in test_mmg.py
    # The published factor on the same states: the sway force into the turn, pinned.
    pub = analyse(path, ShipParams(), model_length=L)['values']
    assert pub['steady_e_y'] == pytest.approx(0.1422893247590097, abs=1e-9)
    assert pub['steady_e_n'] == pytest.approx(v['steady_e_n'], abs=1e-12)   # C_rN untouched
    assert pub['steady_e_x'] == pytest.approx(v['steady_e_x'], abs=1e-12)


def test_cli_json_exit_codes(tmp_path, capsys):
    path = own_turn(tmp_path / 'short.csv', 1.0, hold_s=60.0)     # no 270 deg: n/a, exit 1
    out = tmp_path / 'r.json'
    assert main([path, '--model-length', '3.25', '--json', str(out)]) == 1
    [res] = json.loads(out.read_text())
    assert res['values']['steady_e_y'] is None and 'heading changed only' in (
        res['missing']['steady_e_y'])
    assert res['values']['rms_e_y'] is not None
    assert 'n/a' in capsys.readouterr().out
    assert main([str(tmp_path / 'nope.csv')]) == 2
    assert main([path, '--mmg-crossflow-yaw-factor', '-1']) == 2
