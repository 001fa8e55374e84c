"""The scenario record a bag carries: the values the nodes ran with, from one reading."""

from ship_bags.bag_recorder import scenario_record
from ship_mission.closed_loop import run_batch
from ship_mission.metrics import compute_metrics
from ship_mission.scenario_values import scenario_values
from ship_mission.suite_config import load_config


def test_record_holds_the_checked_values_defaults_included(tmp_path):
    # A scenario that leaves the sim's current and the law out: the record has the defaults.
    minimal = tmp_path / 'minimal.yaml'
    minimal.write_text('waypoint_manager:\n  ros__parameters:\n'
                       '    waypoints_ned: [0, 0, 100, 0, 200, 50]\n')
    record, custom = scenario_record(str(minimal), scenario_values(str(minimal)))
    cfg = load_config(str(minimal))
    assert record['scenario_name'] == custom['scenario_name'] == 'minimal'
    assert record['current_speed'] == repr(cfg.ship.current_speed) == '0.0'
    assert record['model_variant'] == cfg.ship.model_variant == 'literal'
    assert record['guidance_law'] == custom['guidance_law'] == 'vector_field'
    assert record['path_type'] == 'straight'
    assert record['waypoints_ned'] == '[0.0, 0.0, 100.0, 0.0, 200.0, 50.0]'
    assert record['scenario_yaml'] == minimal.read_text()
    assert 'scenario_error' not in record


def test_a_scenario_that_does_not_load_is_kept_as_text_with_the_reason(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('ship_sim:\n  ros__parameters:\n    curent_speed: 0.2\n')
    record, custom = scenario_record(str(bad), scenario_values(str(bad)))
    assert record['scenario_yaml'] == bad.read_text()
    assert 'curent_speed' in record['scenario_error']
    assert 'guidance_law' not in record and 'current_speed' not in record


def test_the_law_that_ran_is_in_the_metrics_and_the_bag_record():
    cfg = load_config('no_current', {'vf_guidance': {'guidance_law': 'los'},
                                     'mission': {'time_limit': 5.0}})
    assert compute_metrics(run_batch(cfg))['guidance_law'] == 'los'
    record, custom = scenario_record(cfg.path, scenario_values(cfg.path))
    assert record['guidance_law'] == custom['guidance_law'] == 'vector_field'
