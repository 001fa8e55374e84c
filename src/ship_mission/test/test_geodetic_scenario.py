"""Scenario files with a datum: geodetic waypoints become NED once, at load time."""

import pytest

from ship_common.params import ParameterError
from ship_common.scenario import load_scenario, ScenarioError, write_scenario
from ship_mission.suite_config import load_config, NODE_WAYPOINTS


def test_paper_straight_geodetic_loads_as_paper_straight():
    geo, flat = load_config('paper_straight_geodetic'), load_config('paper_straight')
    assert geo.datum is not None and flat.datum is None
    assert geo.waypoints.waypoints_ned == pytest.approx(flat.waypoints.waypoints_ned, abs=1e-5)
    # The rest is paper_straight's; the nodes' parameter file carries the metres.
    assert geo.ship == flat.ship and geo.guidance == flat.guidance
    assert geo.autopilot == flat.autopilot
    wp = geo.raw[NODE_WAYPOINTS]
    assert 'waypoints_geodetic' not in wp and wp['waypoints_ned'] == list(
        geo.waypoints.waypoints_ned)


def _variant(tmp_path, edit):
    raw = load_scenario('paper_straight_geodetic')
    edit(raw)
    path = str(tmp_path / 'variant.yaml')
    write_scenario(raw, path)
    return path


@pytest.mark.parametrize('edit,name', [
    (lambda r: r['/**'].pop('datum_lon_deg'), 'datum_lon_deg'),
    (lambda r: r['/**'].pop('datum_lat_deg'), 'datum_lat_deg'),
    (lambda r: [r['/**'].pop(k) for k in ('datum_lat_deg', 'datum_lon_deg')],
     'waypoints_geodetic'),
    (lambda r: r[NODE_WAYPOINTS].update(waypoints_ned=[1.0, 2.0]), 'waypoints_geodetic'),
    (lambda r: r['/**'].update(datum_lat_deg=91.0), 'datum_lat_deg'),
    (lambda r: r[NODE_WAYPOINTS].update(waypoints_geodetic=[53.56, 200.0]),
     'waypoints_geodetic[0]'),
])
def test_a_bad_datum_or_route_is_refused_naming_the_key(tmp_path, edit, name):
    with pytest.raises(ParameterError) as exc:
        load_config(_variant(tmp_path, edit))
    assert exc.value.name == name


def test_the_datum_belongs_to_the_shared_section(tmp_path):
    def edit(raw):
        raw['ship_sim']['datum_lat_deg'] = raw['/**'].pop('datum_lat_deg')
    with pytest.raises(ScenarioError, match='shared /\\*\\* section'):
        load_config(_variant(tmp_path, edit))


def test_a_fix_needs_the_datum(tmp_path):
    with pytest.raises(ParameterError) as exc:
        load_config('paper_straight', {'ship_sim': {'publish_fix': True}})
    assert exc.value.name == 'publish_fix'
    cfg = load_config('paper_straight_geodetic', {'ship_sim': {'publish_fix': True}})
    assert cfg.raw['ship_sim']['publish_fix'] is True
