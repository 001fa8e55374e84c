"""
Guidance laws from other packages (entry points ``vf_guidance.laws``) and the example package.

The example (``examples/vf_law_example``) is installed without pip and without touching the
shared venv: a ``*.dist-info`` made from its ``pyproject.toml`` in a temporary folder, put on
``sys.path`` with the package's source (``importlib.metadata`` finds entry points there as it
finds those of an installed package).
"""

import contextlib
import json
import math
import os
import sys
import tomllib

import numpy as np
import pytest
from rclpy.parameter import Parameter

from ship_common.params import ParameterError
from ship_lab import campaign, compare_laws, convergence
from ship_mission.closed_loop import run_batch
from ship_mission.fleet import run_fleet
from ship_mission.suite_config import load_config, NODE_GUIDANCE
from ship_testing.node_harness import RosHarness
from vf_guidance import plugins
from vf_guidance.guidance import (guidance, GuidanceParams, GuidanceState, initial_guidance_state,
                                  is_plugin_law, LAW_NAMES, law_function, law_los, law_names)
from vf_guidance.node import GuidanceNode

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLE = os.path.join(ROOT, 'examples', 'vf_law_example')


def make_dist(folder, name, version, laws):
    """Write ``<name>-<version>.dist-info`` with the entry points ``laws`` into ``folder``."""
    dist = folder / ('%s-%s.dist-info' % (name.replace('-', '_'), version))
    dist.mkdir()
    (dist / 'METADATA').write_text('Metadata-Version: 2.1\nName: %s\nVersion: %s\n'
                                   % (name, version))
    (dist / 'entry_points.txt').write_text(
        '[%s]\n%s' % (plugins.GROUP, ''.join('%s = %s\n' % kv for kv in laws.items())))


@contextlib.contextmanager
def on_path(*folders):
    """Put folders on sys.path and read the entry points again; undo both afterwards."""
    sys.path[:0] = [str(f) for f in folders]
    plugins.reload()
    try:
        yield
    finally:
        for f in folders:
            sys.path.remove(str(f))
        sys.modules.pop('vf_law_example', None)
        sys.modules.pop('bad_laws', None)
        plugins.reload()


@pytest.fixture
def example(tmp_path):
    """The example package, 'installed' from its pyproject.toml."""
    with open(os.path.join(EXAMPLE, 'pyproject.toml'), 'rb') as f:
        project = tomllib.load(f)['project']
    make_dist(tmp_path, project['name'], project['version'],
              project['entry-points'][plugins.GROUP])
    with on_path(tmp_path, os.path.join(EXAMPLE, 'src')):
        yield


def test_without_plugins_the_laws_are_the_built_ins():
    plugins.reload()
    assert law_names()[:len(LAW_NAMES)] == LAW_NAMES
    assert 'speed_los' not in law_names()
    with pytest.raises(ParameterError, match=r'guidance_law: must be one of vector_field, .*'
                                             r"got 'speed_los'"):
        GuidanceParams(guidance_law='speed_los')


def test_the_example_s_laws_are_offered_and_plugin_los_is_the_built_in(example):
    assert law_names() == LAW_NAMES + ('plugin_los', 'speed_los')
    assert law_function('plugin_los') is law_los
    assert is_plugin_law('speed_los') and not is_plugin_law('los')
    assert GuidanceParams(guidance_law='speed_los').guidance_law == 'speed_los'
    with pytest.raises(ParameterError, match=r"guidance_law: no law 'nosuch' \(laws: "
                                             r'vector_field, .*, plugin_los, speed_los\)'):
        law_function('nosuch')


def test_speed_los_uses_the_measured_speed_by_hand(example):
    # Delta(U) = max(6.5 / 0.41 U, 3.25): 6.5 m at 0.41 m/s, 13 m at 0.82 m/s, 3.25 m at rest.
    p = GuidanceParams(guidance_law='speed_los', crab_source='none')
    for u, delta in ((0.41, 6.5), (0.82, 13.0), (0.0, 3.25)):
        out, _ = guidance(0.0, 6.5, u, 0.0, 0.0, 0.0, 0.0, initial_guidance_state(), p, 0.0,
                          0.0, 0.0)
        assert out.chi_d == pytest.approx(-math.atan(6.5 / delta), abs=1e-12)
    # The same on arrays (one code path for one ship and a batch).
    u = np.array([0.41, 0.82, 0.0])
    out, _ = guidance(0.0 * u, 6.5 + 0.0 * u, u, 0.0 * u, 0.0 * u, 0.0 * u, 0.0 * u,
                      initial_guidance_state(3), p, 0.0)
    assert out.chi_d == pytest.approx(-np.arctan(6.5 / np.array([6.5, 13.0, 3.25])), abs=1e-12)


def test_a_law_receives_the_whole_measured_state():
    seen = []

    def spy(inputs):
        seen.append(inputs)
        return law_los(inputs)
    from vf_guidance import guidance as g
    g.LAWS['spy'] = spy
    try:
        p = GuidanceParams()
        object.__setattr__(p, 'guidance_law', 'spy')     # past the choices: a test-only law
        guidance(10.0, 2.0, 0.4, 0.3, 0.0, 0.0, 0.0, GuidanceState(), p, 0.1, 0.5, 0.02)
    finally:
        del g.LAWS['spy']
    i = seen[0]
    assert (i.x, i.y, i.psi, i.u, i.v, i.r) == (10.0, 2.0, 0.5, 0.4, 0.3, 0.02)
    assert i.U == pytest.approx(0.5, abs=1e-15)                  # hypot(0.4, 0.3)
    assert i.chi == pytest.approx(0.5 + math.atan2(0.3, 0.4), abs=1e-15)
    assert i.y_e == 2.0 and i.gamma_p == 0.0 and i.dt == 0.1
    assert i.beta_c == pytest.approx(math.atan2(0.3, 0.4), abs=1e-15)   # crab source: measured


def test_compare_laws_gives_the_same_numbers_for_los_and_plugin_los(example, tmp_path):
    out = tmp_path / 'out'
    assert compare_laws.main(['--scenarios', 'short_two_legs', 'paper_straight', '--laws', 'los',
                              'plugin_los', 'speed_los', '--out', str(out)]) == 0
    rows = json.loads((out / 'kpi.json').read_text())
    by = {(r['scenario'], r['law']): r for r in rows}
    for scenario in ('short_two_legs', 'paper_straight'):
        a, b = by[(scenario, 'los')], by[(scenario, 'plugin_los')]
        assert {k: v for k, v in a.items() if k != 'law'} == \
            {k: v for k, v in b.items() if k != 'law'}
        # At the paper's speed speed_los is LOS; the speed varies, so its numbers differ a bit.
        assert by[(scenario, 'speed_los')]['outcome'] == a['outcome']


def test_the_fleet_runs_a_plugin_law_as_run_batch_does(example):
    cfg = load_config('short_two_legs', {NODE_GUIDANCE: {'guidance_law': 'speed_los'}})
    one = run_batch(cfg)
    fleet = run_fleet([cfg])[0]
    assert fleet.end_time == one.end_time
    np.testing.assert_allclose(fleet['y_e'], one['y_e'], rtol=0, atol=1e-9)


def test_convergence_and_the_campaign_axis_take_a_plugin_law(example):
    args = convergence.build_parser().parse_args(['--laws', 'los', 'speed_los'])
    assert args.laws == ['los', 'speed_los']
    assert convergence.case_config('speed_los', 5.0).guidance.guidance_law == 'speed_los'
    base, runs, _ = campaign.expand_spec({'base': 'short_two_legs',
                                          'axes': {'guidance_law': ['los', 'speed_los']}})
    cfgs = campaign.configs_for(base, runs)
    assert [c.guidance.guidance_law for c in cfgs] == ['los', 'speed_los']


def test_the_node_takes_a_plugin_law_as_its_guidance_law(example):
    h = RosHarness(GuidanceNode, [Parameter('guidance_law', value='plugin_los')])
    try:
        assert h.node.params.value.guidance_law == 'plugin_los'
        res = h.node.set_parameters([Parameter('guidance_law', value='speed_los')])[0]
        assert res.successful, res.reason
        assert h.node.params.value.guidance_law == 'speed_los'
        res = h.node.set_parameters([Parameter('guidance_law', value='nosuch')])[0]
        assert not res.successful and 'plugin_los, speed_los' in res.reason
    finally:
        h.close()


def test_a_plugin_that_is_not_a_law_or_clashes_is_refused_naming_its_distribution(tmp_path):
    (tmp_path / 'bad_laws.py').write_text(
        'import math\n'
        'from vf_guidance.guidance import law_los\n'
        'def returns_a_float(inputs):\n    return 0.0\n'
        'def raises(inputs):\n    raise RuntimeError("boom")\n')
    make_dist(tmp_path, 'bad-laws', '1.0', {
        'los': 'bad_laws:returns_a_float',                # a built-in's name
        'not_callable': 'math:pi',
        'a_float': 'bad_laws:returns_a_float',
        'raising': 'bad_laws:raises',
        'missing': 'no_such_module:law'})
    make_dist(tmp_path, 'good-laws', '2.0', {'twice': 'bad_laws:law_los'})
    make_dist(tmp_path, 'other-laws', '3.0', {'twice': 'bad_laws:law_los'})
    with on_path(tmp_path):
        with pytest.warns(plugins.LawPluginWarning) as warned:
            assert plugins.plugin_law_names() == ()
        assert len(warned) == 6
        names = ('los', 'not_callable', 'a_float', 'raising', 'missing', 'twice')
        why = {n: plugins.refusal(n) for n in names}
        assert "distribution 'bad-laws'" in why['los']
        assert "'los' is a built-in law" in why['los']
        assert 'it is a float, not callable' in why['not_callable']
        assert 'returned float, not a vf_guidance.guidance.LawResult' in why['a_float']
        assert 'raised RuntimeError: boom' in why['raising']
        assert 'does not load: ModuleNotFoundError' in why['missing']
        assert "registers 'twice' as well" in why['twice']
        assert law_function('los') is law_los             # the built-in stays
        with pytest.raises(ParameterError, match=r"guidance_law: guidance law 'a_float' of "
                                                 r"distribution 'bad-laws' .*refused, not a "
                                                 r'guidance law'):
            GuidanceParams(guidance_law='a_float')
        err = compare_laws.build_parser()
        with pytest.raises(SystemExit):
            err.parse_args(['--laws', 'raising'])


def test_the_compiled_fleet_traces_a_plugin_law_and_refuses_one_it_cannot(example, tmp_path):
    from ship_mission import compiled_fleet
    if not compiled_fleet.available():
        pytest.skip('jax is not installed')
    cfg = load_config('short_two_legs', {NODE_GUIDANCE: {'guidance_law': 'speed_los'}})
    one = run_batch(cfg, time_limit=20.0)
    comp = compiled_fleet.run_fleet_compiled([cfg], ('t', 'y_e', 'psi_d'), time_limit=20.0)[0]
    np.testing.assert_allclose(comp['psi_d'], one['psi_d'], rtol=0, atol=1e-9)
    # A law written with math (floats only) runs in run_batch, not in the compiled fleet.
    (tmp_path / 'math_law.py').write_text(
        'import math\nfrom vf_guidance.guidance import LawResult\n'
        'def law(i):\n    return LawResult(i.gamma_p - math.atan(i.y_e / i.params.delta), '
        'i.beta_c, 1.0, i.state)\n')
    make_dist(tmp_path, 'math-law', '1.0', {'math_los': 'math_law:law'})
    with on_path(tmp_path):
        m = load_config('short_two_legs', {NODE_GUIDANCE: {'guidance_law': 'math_los'}})
        assert run_batch(m, time_limit=5.0).end_time == pytest.approx(5.0)
        with pytest.raises(ValueError, match=r"compiled fleet: the guidance law 'math_los' \(a "
                                             r'plugin\) cannot be traced by JAX'):
            compiled_fleet.run_fleet_compiled([m], ('t', 'y_e'), time_limit=5.0)
    sys.modules.pop('math_law', None)
