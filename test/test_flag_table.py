"""The tools' command lines: one flag per concept, help on every option, docs/tools.md current."""

import importlib.util
import os

import pytest

from ship_common import cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_spec = importlib.util.spec_from_file_location(
    'flag_table', os.path.join(ROOT, 'tools', 'flag_table.py'))
flag_table = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(flag_table)

FOUND = flag_table.parsers()
PARSERS = {name: parser for name, _, parser in FOUND}
#: The command-line tools of the suite (console scripts that are not nodes).
TOOLS = {'run_mission', 'send_waypoints', 'live_view', 'bag_recorder', 'play_bag',
         'analyze_bag', 'compare_laws', 'convergence', 'campaign', 'validate_plant',
         'plant_residuals', 'feasibility_sweep', 'run_figures', 'batch_run',
         'manoeuvring_report'}


def _options():
    return [(name, a) for name, parser in PARSERS.items() for a in flag_table.visible(parser)]


def test_docs_tools_md_holds_what_the_parsers_make_now():
    assert flag_table.stale() == [], (
        'docs/tools.md is stale; run: scripts/with_env.sh python tools/flag_table.py --write')


def test_the_table_has_every_tool():
    assert set(PARSERS) == TOOLS


@pytest.mark.parametrize('name, action', _options(),
                         ids=lambda v: v if isinstance(v, str) else '/'.join(
                             v.option_strings) or v.dest)
def test_every_option_has_help_text(name, action):
    assert (action.help or '').strip(), '%s %s has no help text' % (
        name, '/'.join(action.option_strings) or action.dest)


def test_no_tool_shows_an_old_spelling():
    shown = {(name, s) for name, a in _options() for s in a.option_strings}
    assert {(name, s) for name, s in shown if s in cli.OLD_SPELLINGS} == set()


def test_every_old_spelling_is_a_hidden_alias_of_the_vocabulary():
    for name, parser in PARSERS.items():
        for a in flag_table.hidden_aliases(parser):
            assert a.new.concept in cli.CONCEPTS
            assert not a.option_strings or a.option_strings[0] in cli.OLD_SPELLINGS, name


def test_a_flag_of_the_vocabulary_is_always_made_by_ship_common_cli():
    own = [(name, s) for name, a in _options() for s in a.option_strings
           if s in cli.FLAGS and getattr(a, 'concept', None) != cli.FLAGS[s]]
    assert own == [], 'spelled outside ship_common.cli: %s' % own


def test_a_scenario_is_always_called_scenario_or_scenarios():
    bad = [(name, a.option_strings or a.dest) for name, a in _options()
           if ('scenario' in a.dest or 'scenario name' in (a.help or '').lower())
           and a.option_strings not in (['--scenario'], ['--scenarios'])]
    assert bad == []


#: (tool, argv with the new flag, argv with the old spelling, dest, value)
RENAMED = [
    ('compare_laws', ['--workers', '3'], ['--jobs', '3'], 'workers', 3),
    ('compare_laws', ['--plant', 'mmg'], ['--variant', 'mmg'], 'plant', 'mmg'),
    ('convergence', ['--plant', 'literal'], ['--variant', 'literal'], 'plant', 'literal'),
    ('validate_plant', ['r.csv', '--plants', 'mmg', 'literal'],
     ['r.csv', '--variant', 'mmg', 'literal'], 'plants', ['mmg', 'literal']),
    ('campaign', ['s.yaml', '--quiet'], ['s.yaml', '--no-progress'], 'quiet', True),
    ('analyze_bag', ['bag', '--out', 'figs'], ['bag', '--plot', 'figs'], 'out', 'figs'),
    ('bag_recorder', ['--out', 'b'], ['--output', 'b'], 'out', 'b'),
    ('feasibility_sweep', ['--scenario', 'no_current'], ['--base', 'no_current'], 'scenario',
     'no_current'),
    ('batch_run', ['--scenarios', 'a', 'b'], ['a', 'b'], 'scenarios', ['a', 'b']),
]


@pytest.mark.parametrize('tool, new, old, dest, value', RENAMED,
                         ids=['%s %s' % (r[0], r[2][-1] if r[0] == 'batch_run' else
                                         [s for s in r[2] if s.startswith('--')][0])
                              for r in RENAMED])
def test_the_new_flag_works_and_the_old_spelling_still_does_with_one_line(
        tool, new, old, dest, value, capsys):
    parser = PARSERS[tool]
    assert getattr(parser.parse_args(new), dest) == value
    assert capsys.readouterr().err == ''
    assert getattr(parser.parse_args(old), dest) == value
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('%s: ' % tool) and 'deprecated' in err


def test_every_old_spelling_has_its_test_above():
    tested = {(tool, [s for s in old if s.startswith('--')][0] if tool != 'batch_run'
               else 'NAME ... without --scenarios') for tool, _, old, _, _ in RENAMED}
    have = {(name, a.old_form) for name, parser in PARSERS.items()
            for a in flag_table.hidden_aliases(parser)}
    assert have == tested


def test_batch_run_runs_scenarios_given_the_old_way(capsys):
    from ship_mission.closed_loop import main
    assert main(['no_such_scenario']) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0] == ('batch_run: giving NAME ... without --scenarios is deprecated, use '
                      '--scenarios NAME ...')
    assert err[1].startswith("batch_run: scenario 'no_such_scenario' not found")


def test_batch_run_and_bag_recorder_refuse_a_missing_required_option(capsys):
    from ship_bags import bag_recorder
    from ship_mission import closed_loop
    for main, argv, flag in ((closed_loop.main, [], '--scenarios'),
                             (bag_recorder.main, ['bag_recorder'], '--out')):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert 'the following arguments are required: %s' % flag in capsys.readouterr().err


def test_the_live_view_takes_its_port_as_a_flag_and_run_mission_passes_it_on(capsys):
    from ship_bringup.run_mission import live_view_command
    parser = PARSERS['live_view']
    assert parser.parse_args(['--port', '9001']).port == 9001
    assert parser.parse_args([]).port is None          # the port parameter's, 8765
    for bad in ('70000', '-1', 'http'):
        with pytest.raises(SystemExit):
            parser.parse_args(['--port', bad])
    cmd = live_view_command('s.yaml', 0)
    assert cmd[cmd.index('--port') + 1] == '0' and not any('port:=' in c for c in cmd)
    assert PARSERS['run_mission'].parse_args(['--live', '--live-port', '9002']).live_port == 9002
