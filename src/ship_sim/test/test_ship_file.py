"""Ship files: the Esso Osaka files equal the code's values; bad files are refused by name."""

import dataclasses
import math

import pytest

from ship_sim import esso_osaka, wind
from ship_sim.esso_osaka import ShipParams
from ship_sim.mmg import ESSO_OSAKA_HULL, MmgShip
from ship_sim.plants import make_plant
from ship_sim.ship_file import (check_ship, hull_of, load_ship, scenario_values,
                                ShipFileError)


def test_esso_osaka_mmg_file_is_the_code_hull():
    """Every coefficient of the file is the float the code holds (bit for bit)."""
    hull = hull_of(load_ship('esso_osaka_mmg'))
    for f in dataclasses.fields(hull):
        if f.name != 'name':
            assert getattr(hull, f.name) == getattr(ESSO_OSAKA_HULL, f.name), f.name


def test_esso_osaka_mmg_file_sets_the_code_defaults():
    """The ship_sim values the file sets are ShipParams' defaults (and mmg)."""
    vals = scenario_values(load_ship('esso_osaka_mmg'))['ship_sim']
    d = ShipParams()
    assert vals['model_variant'] == 'mmg'
    for key in ('scale', 'rudder_limit', 'rudder_rate_limit', 'rudder_time_constant',
                'shaft_speed_max'):
        assert vals[key] == getattr(d, key), key


def test_esso_osaka_mmg_file_wind_is_the_code_wind():
    """The wind section holds the numbers ship_sim.wind uses, and the published geometry."""
    w = load_ship('esso_osaka_mmg').doc['wind']
    assert (w['CD_t'], w['CD_lAF_ahead'], w['CD_lAF_astern'], w['delta']) == (
        wind.CD_T, wind.CD_LAF_AHEAD, wind.CD_LAF_ASTERN, wind.DELTA_W)
    assert w['frontal_area_m2'] / 3.0 ** 2 == wind.A_F_L2
    assert w['lateral_area_m2'] / 3.0 ** 2 == wind.A_L_L2
    assert w['lateral_centroid_L'] == wind.S_L_L
    assert w['fujiwara']['AOD'] == 0.1423 and w['fujiwara']['LCW'] == -0.01299


def test_literal_file_is_the_code_table():
    """The literal file's Abkowitz table is ship_sim.esso_osaka's constants."""
    ship = load_ship('esso_osaka_literal')
    for key, value in ship.doc['abkowitz'].items():
        code = ShipParams().thrust_nn if key == 'T_NN' else getattr(esso_osaka, key)
        assert value == code, key
    assert scenario_values(ship)['ship_sim']['model_variant'] == 'literal'


def test_named_ship_gives_the_same_plant():
    """ShipParams(ship=esso_osaka_mmg) integrates exactly as the built-in MMG plant."""
    a = make_plant(ShipParams(model_variant='mmg'), 0.41)
    b = make_plant(ShipParams(model_variant='mmg', ship='esso_osaka_mmg'), 0.41)
    args = (0.4, 0.02, -0.01, 0.2, 9.5)
    assert a.forces(*args) == b.forces(*args)


def test_kvlcc2_is_the_7m_model():
    """Plant length 7 m; mass from the displacement; polynomial hull; Y&Y's wake."""
    ship = load_ship('kvlcc2')
    assert ship.lpp_m == pytest.approx(7.0, abs=1e-12)
    h = hull_of(ship)
    assert h.mass == pytest.approx(3.27 / (0.5 * 7.0 ** 2 * 0.46))
    assert h.ij == pytest.approx(h.mass * 0.25 ** 2 + 0.011)
    assert (h.hull_form, h.wake, h.x_0f) == ('polynomial', 'yasukawa', -0.022)
    # straight ahead at rest in yaw: Y = N = 0 with the rudder amidships
    p = ShipParams(**scenario_values(ship)['ship_sim'])
    plant = MmgShip(p, 1.179, hull=h)
    n = plant.shaft_speed_for(1.179)
    X, Y, N = plant.forces(1.179, 0.0, 0.0, 0.0, n)
    assert (X, Y, N) == (pytest.approx(0.0, abs=1e-9), 0.0, 0.0)


def _doc():
    import copy
    return copy.deepcopy(dict(load_ship('kvlcc2').doc))


@pytest.mark.parametrize('edit, message', [
    (lambda d: d['mmg'].__setitem__('Y_vv', 0.1), 'mmg.Y_vv is not a ship-file key (did you '
     'mean Y_vvv?)'),
    (lambda d: d.__setitem__('actuator', {}), 'actuator is not a ship-file key (did you mean '
     'actuators?)'),
    (lambda d: d['actuators'].__setitem__('rudder_limit_deg', 120.0),
     'actuators.rudder_limit_deg = 120.0 is out of range'),
    (lambda d: d['mmg'].pop('R_0'), 'mmg.R_0 is missing'),
    (lambda d: d['mmg'].__setitem__('wake', 'kijima'), 'mmg.wake = '),
    (lambda d: d['particulars'].__setitem__('mass_prime', 0.3), 'particulars needs exactly one'),
])
def test_bad_files_are_refused_by_name(edit, message):
    """Unknown keys (with the nearest), ranges, missing keys: the file and the key named."""
    doc = _doc()
    edit(doc)
    with pytest.raises(ShipFileError) as err:
        check_ship(doc, 'my_ship.yaml')
    assert 'my_ship.yaml' in str(err.value) and message in str(err.value)


def test_unknown_ship_name_is_refused():
    """A ship that is not there, with the nearest name."""
    with pytest.raises(ShipFileError, match='did you mean kvlcc2'):
        load_ship('kvlc2')


def test_rudder_limit_is_35_deg():
    """The files' 35 deg is the suite's rudder stop."""
    assert math.radians(load_ship('kvlcc2').doc['actuators']['rudder_limit_deg']) == \
        ShipParams().rudder_limit
