"""validate_plant: records of the project's own plant (known answers) and hand-made cases."""

import json
import math

import numpy as np
import pytest

from ship_lab.validate_plant import (CSV_COLUMNS, WIND_COLUMNS, find_manoeuvre, froude_scale, main,
                                     read_record, RecordError, turn_metrics, validate,
                                     zigzag_metrics)
from ship_sim.esso_osaka import ShipParams, ShipState
from ship_sim.plants import make_plant

HEADER = list(CSV_COLUMNS) + ['wind_velo_true [m/s]']
L = 3.25        # the plant's length at the default scale: records in it need no scaling


def write_csv(path, rows, header=HEADER, tail=''):
    with open(path, 'w', encoding='utf-8') as f:
        f.write(','.join(header) + '\n')
        for row in rows:
            f.write(','.join(repr(float(v)) for v in row) + '\n')
        f.write(tail)
    return str(path)


def own_record(path, variant, zigzag=None, hold_s=120.0, dt=0.1, before=0.1, wind=None,
               crossflow_yaw_factor=1.0):
    """
    Simulate the plant with a held command (logged as the record's rudder) and write it.

    Straight for ``before`` s at 0.41 m/s, then 35 deg to starboard for hold_s (a turn), or a
    heading-triggered zigzag of +-20 deg with the check heading ``zigzag`` [deg]; then 5 s at 0.
    With ``wind`` (a function of t giving the true wind's speed and the direction it comes
    from) the plant feels that wind and the record gets the two wind columns.
    The record starts at 0.41 m/s, the speed at which validate_plant takes the literal plant's
    rudder inflow c0 (its speed at execute), so that the replay is the same computation.
    """
    plant = make_plant(ShipParams(model_variant=variant,
                                  mmg_crossflow_yaw_factor=crossflow_yaw_factor), 0.41)
    n = plant.shaft_speed_for(0.41)
    x = ShipState(0.41, 0.0, 0.0, 1.0, 2.0, 0.3, 0.0)
    rows = []
    side = 1.0
    check = math.radians(zigzag or 0.0)
    steps = int(round((before + 5.0 + hold_s) / dt))
    for k in range(steps + 1):
        t = k * dt
        if t < before - 1e-9 or t > before + hold_s:
            cmd = 0.0
        elif zigzag is None:
            cmd = math.radians(35.0)
        else:
            if side * (x.psi - 0.3) >= check:
                # validate_plant's check heading: the heading change at the first reversal.
                check = side * (x.psi - 0.3)
                side = -side
            cmd = side * math.radians(20.0)
        if wind is None:
            rows.append((t, x.x, x.y, x.u_r, x.v_r, x.psi, x.r, n, cmd, 1.0))
        else:
            speed, frm = wind(t)
            plant.set_wind(speed, frm)
            rows.append((t, x.x, x.y, x.u_r, x.v_r, x.psi, x.r, n, cmd, speed, frm))
        x = plant.step(x, cmd, n, (k + 1) * dt - t)    # the steps between the stamps
    if wind is None:
        return write_csv(path, rows)
    return write_csv(path, rows, header=list(CSV_COLUMNS) + list(WIND_COLUMNS))


def test_the_own_plant_s_turn_replays_exactly(tmp_path):
    path = own_record(tmp_path / 'turn_own.csv', 'literal')
    [res] = validate([path], ['literal'], model_length=L)
    assert res['kind'] == 'turn' and res['variant'] == 'literal' and res['test'] == 'turn_own'
    assert res['missing'] == {}
    for key in ('advance_L', 'tactical_diameter_L', 'steady_turn_rate_deg_s', 'speed_ratio'):
        assert res['plant'][key] == pytest.approx(res['measured'][key], abs=1e-9), key
    assert res['plant']['r_rms_deg_s'] == pytest.approx(0.0, abs=1e-9)
    # Over the measured steady window: the same as the plant's own window on its own record.
    assert res['plant']['rate_in_measured_window_deg_s'] == pytest.approx(
        res['measured']['steady_turn_rate_deg_s'], abs=1e-9)
    assert res['plant']['speed_ratio_in_measured_window'] == pytest.approx(
        res['measured']['speed_ratio'], abs=1e-9)
    assert res['plant']['position_error_30_m'] == pytest.approx(0.0, abs=1e-9)
    assert res['plant']['position_error_60_m'] == pytest.approx(0.0, abs=1e-9)
    # The literal plant keeps most of its speed in a 35-deg turn (issue 18's finding).
    assert 0.8 < res['measured']['speed_ratio'] < 1.1


def test_the_corrected_mmg_turn_replays_exactly_only_with_its_factor(tmp_path, capsys):
    path = own_record(tmp_path / 'turn_04.csv', 'mmg', crossflow_yaw_factor=0.4)
    out = tmp_path / 'o.json'
    assert main([path, '--plants', 'mmg', '--model-length', '3.25',
                 '--mmg-crossflow-yaw-factor', '0.4', '--json', str(out)]) == 0
    [res] = json.loads(out.read_text())
    for key in ('advance_L', 'tactical_diameter_L', 'steady_turn_rate_deg_s', 'speed_ratio'):
        assert res['plant'][key] == pytest.approx(res['measured'][key], abs=1e-9), key
    assert res['plant']['r_rms_deg_s'] == pytest.approx(0.0, abs=1e-9)
    # The published model (the default) keeps more speed on the same record.
    [pub] = validate([path], ['mmg'], model_length=L)
    assert pub['plant']['speed_ratio'] > res['measured']['speed_ratio'] + 0.05
    assert main([path, '--mmg-crossflow-yaw-factor', '-1']) == 2
    assert 'mmg-crossflow-yaw-factor' in capsys.readouterr().err


def test_the_own_plant_s_zigzag_replays_exactly_with_its_check_heading(tmp_path):
    path = own_record(tmp_path / 'zz_own.csv', 'mmg', zigzag=20.0, hold_s=150.0)
    [res] = validate([path], ['mmg'], model_length=L)
    assert res['kind'] == 'zigzag'
    for key in ('overshoot1_deg', 'overshoot2_deg', 'time_to_first_reversal_s'):
        assert res['measured'][key] is not None, res['missing']
        assert res['plant'][key] == pytest.approx(res['measured'][key], abs=1e-9), key
    assert res['plant']['r_rms_deg_s'] == pytest.approx(0.0, abs=1e-9)
    assert res['plant']['position_error_60_m'] == pytest.approx(0.0, abs=1e-9)
    # The other plant, on the same record, differs (and says by how much).
    [lit] = validate([path], ['literal'], model_length=L)
    assert lit['plant']['r_rms_deg_s'] > 0.5


def test_the_own_plant_s_turn_in_a_gusty_wind_replays_exactly_with_the_measured_wind(
        tmp_path, capsys):
    def gust(t):
        return 0.3 + 0.4 * math.sin(0.05 * t), 1.0 + 0.01 * t
    path = own_record(tmp_path / 'turn_wind.csv', 'mmg', wind=gust)
    [res] = validate([path], ['mmg'], model_length=L, wind='measured')
    assert res['wind'] == 'measured' and res['missing'] == {}
    for key in ('advance_L', 'tactical_diameter_L', 'steady_turn_rate_deg_s', 'speed_ratio'):
        assert res['plant'][key] == pytest.approx(res['measured'][key], abs=1e-9), key
    assert res['plant']['r_rms_deg_s'] == pytest.approx(0.0, abs=1e-9)
    assert res['plant']['position_error_60_m'] == pytest.approx(0.0, abs=1e-9)
    # Without the wind the same plant misses the record.
    [calm] = validate([path], ['mmg'], model_length=L, wind='none')
    assert calm['plant']['position_error_60_m'] > 0.05
    # --wind measured needs both wind columns: one line, exit 2.
    assert main([own_record(tmp_path / 'no_dir.csv', 'mmg', hold_s=20.0),
                 '--model-length', '3.25', '--wind', 'measured']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'wind_dir_true [rad]' in err and '--wind none' in err


def test_turn_metrics_of_a_hand_made_circle():
    # Radius 2 L at 1 deg/s, starting north from (0, 0) and turning to starboard.
    w = math.radians(1.0)
    R = 2.0 * L
    t = np.arange(0.0, 800.0, 0.1)
    psi = w * t
    x, y = R * np.sin(psi), R * (1.0 - np.cos(psi))
    u = np.full_like(t, R * w)
    out, why = turn_metrics(t, x, y, np.angle(np.exp(1j * psi)), u, 0 * t, np.full_like(t, w),
                            1.0, L)
    assert why == {}
    assert out['advance_L'] == pytest.approx(2.0, abs=1e-4)
    assert out['tactical_diameter_L'] == pytest.approx(4.0, abs=1e-4)
    assert out['steady_turn_rate_deg_s'] == pytest.approx(1.0, abs=1e-12)
    assert out['speed_ratio'] == pytest.approx(1.0, abs=1e-12)
    # Only 250 deg of heading change: no steady window, said so.
    k = int(250.0 / 0.1)
    out, why = turn_metrics(t[:k], x[:k], y[:k], psi[:k], u[:k], u[:k] * 0, u[:k] * 0 + w, 1.0,
                            L)
    assert out['steady_turn_rate_deg_s'] is None and '270 needed' in why['speed_ratio']
    assert out['tactical_diameter_L'] == pytest.approx(4.0, abs=1e-4)


def test_zigzag_metrics_of_a_hand_made_heading():
    # Heading: up to 25 deg (check 20 at the first reversal), down to -28, back up.
    t = np.arange(0.0, 60.0, 1.0)
    h = np.interp(t, [0, 10, 15, 30, 35, 59], [0, 20, 25, -23, -28, 0])
    out, why, psi_c = zigzag_metrics(t, np.radians(h), (10, 30), 1.0)
    assert math.degrees(psi_c) == pytest.approx(20.0)
    assert out['overshoot1_deg'] == pytest.approx(5.0)
    assert out['overshoot2_deg'] == pytest.approx(8.0)
    assert out['time_to_first_reversal_s'] == 10.0
    out, why, _ = zigzag_metrics(t, np.radians(h), (10,), 1.0)
    assert out['overshoot2_deg'] is None and 'reversed only 1' in why['overshoot2_deg']


def test_froude_scaling_by_hand(tmp_path):
    # Columns in HEADER's order: t, x, y, u, v, psi, r, n, delta, wind.
    rows = [(k * 0.1, 1.0, 2.0, 0.5, 0.1, 0.2, 0.01, 10.0, 0.3, 0.0) for k in range(30)]
    s = froude_scale(read_record(write_csv(tmp_path / 'r.csv', rows)), 4.0)
    assert (s.t[1], s.x[0], s.y[0], s.u[0], s.v[0], s.n[0], s.r[0], s.delta[0], s.psi[0]) == (
        0.2, 4.0, 8.0, 1.0, 0.2, 5.0, 0.005, 0.3, 0.2)


@pytest.mark.parametrize('content, message', [
    ('t [s],u_velo [m/s]\n0,1\n', 'no column x_position_mid [m]'),
    (','.join(HEADER) + '\n' + '0,1,2\n', 'a required value is missing'),
    (','.join(HEADER) + '\n' + ','.join(['nan'] * len(HEADER)) + '\n', 'NaN or infinite'),
    (','.join(HEADER) + '\n' + ','.join(['0'] * len(HEADER)) + '\n', 'at least 20 needed'),
    ('\x00\xff\xfe', ''),
])
def test_bad_files_are_one_line_and_exit_2(tmp_path, capsys, content, message):
    path = tmp_path / 'bad.csv'
    path.write_bytes(content.encode('latin-1'))
    assert main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('validate_plant: ') and message in err


def test_missing_file_no_manoeuvre_and_time_going_back_exit_2(tmp_path, capsys):
    assert main([str(tmp_path / 'nope.csv')]) == 2
    assert 'nope.csv' in capsys.readouterr().err
    rows = [(k * 0.1, 0, 0, 0.4, 0, 0, 0, 10, 0.0, 0) for k in range(50)]
    assert main([write_csv(tmp_path / 'straight.csv', rows)]) == 2
    assert 'no manoeuvre' in capsys.readouterr().err
    rows[10] = (0.0,) + rows[10][1:]
    with pytest.raises(RecordError, match='time does not increase'):
        read_record(write_csv(tmp_path / 'back.csv', rows))


def test_empty_trailing_rows_are_the_end_of_the_data(tmp_path):
    path = own_record(tmp_path / 'turn_own.csv', 'literal', hold_s=20.0)
    text = open(path).read() + ',,,,,,,,,,\n' * 3
    open(path, 'w').write(text)
    rec = read_record(path)
    assert len(rec.t) == 252 and find_manoeuvre(rec).kind == 'turn'


def test_json_and_exit_1_when_a_value_cannot_be_computed(tmp_path, capsys):
    # 20 s of rudder: the literal plant turns about 100 deg, short of a steady window.
    path = own_record(tmp_path / 'short.csv', 'literal', hold_s=20.0)
    out = tmp_path / 'o.json'
    assert main([path, '--plants', 'literal', 'mmg', '--model-length', '3.25', '--wind',
                 'none', '--json', str(out), '--out', str(tmp_path / 'figs')]) == 1
    text = capsys.readouterr().out
    assert 'short, measured, steady_turn_rate_deg_s: n/a' in text
    data = json.loads(out.read_text())
    assert [d['variant'] for d in data] == ['literal', 'mmg']
    for d in data:
        assert set(d) >= {'test', 'kind', 'variant', 'measured', 'plant', 'missing'}
        assert d['measured']['steady_turn_rate_deg_s'] is None
        assert 'steady_turn_rate_deg_s' in d['missing']['measured']
        assert set(d['plant']) >= {'advance_L', 'r_rms_deg_s', 'position_error_30_m'}
        assert d['plant']['position_error_60_m'] is None
    assert (tmp_path / 'figs' / 'short.png').exists()
