"""ship_common.cli: the shared options, their hidden old spellings and their checks."""

import argparse

import pytest

from ship_common import cli
from ship_common.params import ParameterError, Spec


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='tool')
    cli.add_workers(ap, 1, '1', aliases=('--jobs',))
    cli.add_quiet(ap, 'progress line', aliases=('--no-progress',))
    cli.add_plants(ap, ('a', 'b', 'c'), aliases=('--variant',))
    cli.add_laws(ap, ('los', 'ilos', 'alos'), default=('los',))
    return ap


def test_the_new_flags_parse_without_a_word_on_stderr(capsys):
    args = _parser().parse_args(['--workers', '3', '--quiet', '--plants', 'b', 'c'])
    assert (args.workers, args.quiet, args.plants) == (3, True, ['b', 'c'])
    assert capsys.readouterr().err == ''


def test_an_old_spelling_acts_as_the_new_flag_and_says_so_in_one_line_each(capsys):
    args = _parser().parse_args(['--jobs', '3', '--no-progress', '--variant', 'b', 'c'])
    assert (args.workers, args.quiet, args.plants) == (3, True, ['b', 'c'])
    assert capsys.readouterr().err == ('tool: --jobs is deprecated, use --workers\n'
                                       'tool: --no-progress is deprecated, use --quiet\n'
                                       'tool: --variant is deprecated, use --plants\n')


def test_an_old_spelling_is_checked_as_the_new_flag():
    with pytest.raises(SystemExit) as exc:
        _parser().parse_args(['--variant', 'd'])       # not a choice
    assert exc.value.code == 2
    with pytest.raises(SystemExit):
        _parser().parse_args(['--jobs', 'two'])        # not an int


def test_an_old_spelling_is_hidden_from_help():
    text = _parser().format_help()
    assert '--workers' in text and '--jobs' not in text and '--no-progress' not in text
    assert '--variant' not in text


def test_defaults_stand_when_nothing_is_given():
    args = _parser().parse_args([])
    assert (args.workers, args.quiet, args.plants, args.laws) == (1, False, ['a', 'b', 'c'],
                                                                  ['los'])


@pytest.mark.parametrize('argv, laws', [
    (['--laws', 'los', 'ilos'], ['los', 'ilos']),
    (['--laws', 'los,ilos'], ['los', 'ilos']),
    (['--laws', 'alos,', 'los'], ['alos', 'los']),
])
def test_laws_are_space_or_comma_separated(argv, laws):
    assert _parser().parse_args(argv).laws == laws


def test_an_unknown_law_is_refused_with_the_choices(capsys):
    with pytest.raises(SystemExit) as exc:
        _parser().parse_args(['--laws', 'los,pid'])
    assert exc.value.code == 2
    assert "invalid choice: 'pid' (choose from los, ilos, alos)" in capsys.readouterr().err


def test_scenarios_without_the_flag_are_the_old_form_and_add_to_those_with_it(capsys):
    ap = argparse.ArgumentParser(prog='batch')
    cli.add_scenarios(ap, required=True, positional_alias=True)
    args = ap.parse_args(['--scenarios', 'a', 'b'])
    assert args.scenarios == ['a', 'b'] and capsys.readouterr().err == ''
    args = ap.parse_args(['a', 'b'])
    assert args.scenarios == ['a', 'b']
    assert capsys.readouterr().err == ('batch: giving NAME ... without --scenarios is '
                                       'deprecated, use --scenarios NAME ...\n')
    assert ap.parse_args(['a', '--scenarios', 'b']).scenarios == ['a', 'b']
    assert 'old_scenarios' not in ap.format_help()


def test_a_required_option_may_be_given_by_its_old_spelling_but_not_left_out(capsys):
    ap = argparse.ArgumentParser(prog='rec')
    cli.add_out(ap, 'the bag', required=True, aliases=('--output',))
    cli.check_required(ap, ap.parse_args(['--out', 'd']))
    args = ap.parse_args(['--output', 'd'])
    cli.check_required(ap, args)
    assert args.out == 'd'
    with pytest.raises(SystemExit) as exc:
        cli.check_required(ap, ap.parse_args([]))
    assert exc.value.code == 2
    assert 'the following arguments are required: --out' in capsys.readouterr().err


def test_every_shared_option_is_marked_with_its_concept():
    ap = argparse.ArgumentParser()
    made = [cli.add_scenario(ap), cli.add_scenarios(ap), cli.add_out(ap, 'x'),
            cli.add_json(ap, 'x'), cli.add_workers(ap, 1, '1'), cli.add_quiet(ap, 'x'),
            cli.add_plant(ap, ('a',)), cli.add_plants(ap, ('a',)), *cli.add_seeds(ap, 'x'),
            cli.add_laws(ap, ('a',), ('a',)), cli.add_ship(ap), *cli.add_geodetic(ap, 'x')]
    assert {a.option_strings[0]: a.concept for a in made} == cli.FLAGS
    assert list(cli.FLAGS.values()) == list(cli.CONCEPTS)


def test_number_checks_the_range_and_wholeness():
    port = cli.number(Spec('port', '', 0, 65535), integer=True)
    assert port('8765') == 8765
    for bad in ('70000', '-1', '1.5', 'x'):
        with pytest.raises(argparse.ArgumentTypeError):
            port(bad)
    assert cli.number(Spec('t', 's', 0.0, 10.0))('2.5') == 2.5


def test_a_datum_is_lat_lon_and_an_optional_height():
    from ship_common.geodesy import Datum
    assert cli.datum_from_text('53.5615, 10.005') == Datum(53.5615, 10.005, 0.0)
    assert cli.datum_from_text('-33.9,18.4,12') == Datum(-33.9, 18.4, 12.0)
    for bad, name in (('53.5', 'datum'), ('1,2,3,4', 'datum'), ('x,1', 'datum'),
                      ('91,0', 'datum_lat_deg'), ('0,181', 'datum_lon_deg')):
        with pytest.raises(ParameterError) as exc:
            cli.datum_from_text(bad)
        assert exc.value.name == name, bad
