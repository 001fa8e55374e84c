"""
The suite's command-line words: one flag name and one help text per concept (docs/tools.md).

Every tool builds its parser with these functions, so that two tools cannot name one concept
in two ways or explain it in two wordings:

* :func:`add_scenario` ``--scenario NAME``, :func:`add_scenarios` ``--scenarios NAME ...``;
* :func:`add_out` ``--out DIR`` (an output folder), :func:`add_json` ``--json FILE`` (a file);
* :func:`add_workers` ``--workers N``, :func:`add_quiet` ``--quiet``;
* :func:`add_plant` ``--plant VARIANT``, :func:`add_plants` ``--plants VARIANT ...``;
* :func:`add_seeds` ``--seeds N`` and ``--first-seed S``; :func:`add_laws` ``--laws LAW ...``;
* :func:`add_ship` ``--ship NAME`` (a ship file, ship_sim.ship_file).
* :func:`add_geodetic` ``--geodetic`` and ``--datum LAT,LON[,ALT]`` (:func:`datum_from_text`).

Each returns the new :class:`argparse.Action`, marked with its concept (``action.concept``, a
key of :data:`CONCEPTS`), which ``test/test_flag_table.py`` uses to check that a tool spells a
word of the vocabulary only through this module. An old spelling (``--jobs``, ``--plot``)
stays accepted as a hidden alias (:func:`add_alias`) that does what the new flag does and
prints one deprecation line on stderr. An option that must be given while an alias may stand
for it is checked after parsing (:func:`check_required`). :func:`number` is the argparse type
of a number checked against a parameter :class:`ship_common.params.Spec`. Pure: argparse only.
"""

import argparse
import sys
from typing import Any, Callable, Sequence

from ship_common.params import (fixed_choices, number_from_text, OpenChoices, ParameterError,
                                Spec)

#: The vocabulary: concept -> (the flag as typed, what it means), in the order of docs/tools.md.
CONCEPTS = {
    'scenario': ('--scenario NAME', 'the one scenario of a run'),
    'scenarios': ('--scenarios NAME ...', 'the scenarios of a tool that runs several'),
    'out': ('--out DIR', 'the folder a tool writes its results into'),
    'json': ('--json FILE', 'a file the results are written to, as JSON'),
    'workers': ('--workers N', 'processes that run at once'),
    'quiet': ('--quiet', 'no progress output'),
    'plant': ('--plant VARIANT', 'the plant model variant of every run'),
    'plants': ('--plants VARIANT ...', 'the plant model variants a tool compares'),
    'seeds': ('--seeds N', 'how many seeds every run is repeated with'),
    'first-seed': ('--first-seed S', 'the first of those seeds'),
    'laws': ('--laws LAW ...', 'the guidance laws to run'),
    'ship': ('--ship NAME', 'the ship (hull, actuators, autopilot gains) of every run'),
    'geodetic': ('--geodetic', 'positions given as latitude, longitude [deg] (WGS 84)'),
    'datum': ('--datum LAT,LON[,ALT]', 'the origin of map for latitudes and longitudes'),
}
#: The flags of the vocabulary, each with its concept (the ``concept`` of its action).
FLAGS = {form.split()[0]: concept for concept, (form, _) in CONCEPTS.items()}
#: Old spellings, kept only as hidden aliases: old flag -> the flag that replaces it.
OLD_SPELLINGS = {
    '--jobs': '--workers', '--no-progress': '--quiet', '--plot': '--out', '--output': '--out',
    '--variant': '--plant or --plants', '--base': '--scenario',
}

SCENARIO_HELP = 'scenario name (config/scenarios/NAME.yaml) or a YAML path'


def deprecation(prog: str, old: str, new: str) -> str:
    """Return the one line an old spelling prints on stderr."""
    return '%s: %s is deprecated, use %s' % (prog, old, new)


class _Alias(argparse.Action):
    """A hidden old spelling: prints its deprecation line, then acts as the new option."""

    def __init__(self, option_strings: list[str], dest: str, new: argparse.Action,
                 **kwargs: Any) -> None:
        super().__init__(option_strings, dest, **kwargs)
        self.new = new
        self.old_form = option_strings[0]

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        print(deprecation(parser.prog, option_string or self.old_form,
                          self.new.option_strings[0]), file=sys.stderr)
        self.new(parser, namespace, values, option_string)


class _PositionalAlias(argparse.Action):
    """Values given without their flag (the old form): added to those given with it."""

    def __init__(self, option_strings: list[str], dest: str, new: argparse.Action,
                 **kwargs: Any) -> None:
        super().__init__(option_strings, dest, **kwargs)
        self.new = new
        self.old_form = '%s ... without %s' % (new.metavar, new.option_strings[0])

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        # called only with values: its default, SUPPRESS, is not passed on
        print(deprecation(parser.prog, 'giving %s' % self.old_form,
                          '%s %s ...' % (self.new.option_strings[0], self.new.metavar)),
              file=sys.stderr)
        setattr(namespace, self.new.dest,
                list(getattr(namespace, self.new.dest, None) or []) + list(values))


def add_alias(parser: argparse.ArgumentParser, old: str, new: argparse.Action) -> None:
    """Accept ``old`` as a hidden, deprecated spelling of the option ``new``."""
    parser.add_argument(old, dest=new.dest, action=_Alias, new=new, nargs=new.nargs,
                        type=new.type, choices=new.choices, metavar=new.metavar,
                        default=argparse.SUPPRESS, help=argparse.SUPPRESS)


def check_required(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """
    Exit through ``parser.error`` (status 2) when an option made with ``required=True`` is empty.

    argparse's own ``required`` would refuse the option's alias (a different action) alone.
    """
    for action in parser._actions:
        if getattr(action, 'needed', False) and not getattr(args, action.dest, None):
            parser.error('the following arguments are required: %s' % action.option_strings[0])


def _mark(action: argparse.Action, concept: str, needed: bool = False) -> argparse.Action:
    action.concept = concept     # type: ignore[attr-defined]
    action.needed = needed       # type: ignore[attr-defined]
    return action


def _default_note(text: str | None) -> str:
    return '' if text is None else ' (default: %s)' % text


def add_scenario(parser: argparse.ArgumentParser, default: str | None = None,
                 what: str = '', aliases: Sequence[str] = ()) -> argparse.Action:
    """``--scenario NAME``: the one scenario of a run; ``what`` says what the tool takes of it."""
    act = parser.add_argument(
        '--scenario', default=default, metavar='NAME',
        help=SCENARIO_HELP + (': ' + what if what else '') + _default_note(default))
    for old in aliases:
        add_alias(parser, old, act)
    return _mark(act, 'scenario')


def add_scenarios(parser: argparse.ArgumentParser, default: Sequence[str] | None = None,
                  required: bool = False, positional_alias: bool = False) -> argparse.Action:
    """
    ``--scenarios NAME ...``: the scenarios of a tool that runs several.

    ``positional_alias``: names given without the flag count too (the old form), with a
    deprecation line. ``required``: checked by :func:`check_required`.
    """
    # with the old form beside it, the flag adds to what was given before it (either way)
    act = parser.add_argument(
        '--scenarios', nargs='+', metavar='NAME', action='extend' if positional_alias else None,
        default=None if default is None else list(default),
        help='scenario names (config/scenarios/NAME.yaml) or YAML paths'
        + _default_note(None if default is None else ' '.join(default)))
    if positional_alias:
        parser.add_argument('old_scenarios', nargs='*', action=_PositionalAlias, new=act,
                            metavar='NAME', default=argparse.SUPPRESS,
                            help=argparse.SUPPRESS)
    return _mark(act, 'scenarios', needed=required)


def add_out(parser: argparse.ArgumentParser, what: str, default_text: str | None = None,
            required: bool = False, aliases: Sequence[str] = ()) -> argparse.Action:
    """``--out DIR``: the folder a tool writes ``what`` into (``required``: check_required)."""
    act = parser.add_argument('--out', metavar='DIR', default=None,
                              help='output folder: %s%s' % (what, _default_note(default_text)))
    for old in aliases:
        add_alias(parser, old, act)
    return _mark(act, 'out', needed=required)


def add_json(parser: argparse.ArgumentParser, what: str) -> argparse.Action:
    """``--json FILE``: the file a tool writes ``what`` into, as JSON."""
    act = parser.add_argument('--json', metavar='FILE', default=None,
                              help='write %s to this file (JSON)' % what)
    return _mark(act, 'json')


def add_workers(parser: argparse.ArgumentParser, default: int | None, default_text: str,
                note: str = '', aliases: Sequence[str] = ()) -> argparse.Action:
    """``--workers N``: how many processes run at once."""
    act = parser.add_argument('--workers', type=int, default=default, metavar='N',
                              help='worker processes to run at once%s%s'
                              % (_default_note(default_text), '; ' + note if note else ''))
    for old in aliases:
        add_alias(parser, old, act)
    return _mark(act, 'workers')


def add_quiet(parser: argparse.ArgumentParser, what: str,
              aliases: Sequence[str] = ()) -> argparse.Action:
    """``--quiet``: no progress output (``what`` names it)."""
    act = parser.add_argument('--quiet', action='store_true', help='no %s' % what)
    for old in aliases:
        add_alias(parser, old, act)
    return _mark(act, 'quiet')


def add_plant(parser: argparse.ArgumentParser, choices: Sequence[str],
              default_text: str = "the scenario's",
              aliases: Sequence[str] = ()) -> argparse.Action:
    """``--plant VARIANT``: the plant model variant of every run (ship_sim.model_variant)."""
    act = parser.add_argument('--plant', choices=tuple(choices), default=None, metavar='VARIANT',
                              help='plant model variant (ship_sim.model_variant), one of %s%s'
                              % (', '.join(choices), _default_note(default_text)))
    for old in aliases:
        add_alias(parser, old, act)
    return _mark(act, 'plant')


def add_plants(parser: argparse.ArgumentParser, choices: Sequence[str],
               aliases: Sequence[str] = ()) -> argparse.Action:
    """``--plants VARIANT ...``: the plant model variants a tool compares."""
    act = parser.add_argument('--plants', nargs='+', choices=tuple(choices),
                              default=list(choices), metavar='VARIANT',
                              help='plant model variants (ship_sim.model_variant), of %s '
                              '(default: all)' % ', '.join(choices))
    for old in aliases:
        add_alias(parser, old, act)
    return _mark(act, 'plants')


def add_seeds(parser: argparse.ArgumentParser, what: str) -> tuple[argparse.Action,
                                                                   argparse.Action]:
    """``--seeds N`` (``what`` the tool does with N seeds) and ``--first-seed S``."""
    seeds = parser.add_argument('--seeds', type=int, default=0, metavar='N',
                                help="run with N seeds, the scenario's seed and the next "
                                'N - 1 (or from --first-seed): %s' % what)
    first = parser.add_argument('--first-seed', type=int, default=None, metavar='S',
                                help="with --seeds: the first seed (default: each scenario's "
                                'own)')
    return _mark(seeds, 'seeds'), _mark(first, 'first-seed')


class _Names(argparse.Action):
    """Names given space- or comma-separated (``a b``, ``a,b``), each one of ``choices``."""

    def __init__(self, option_strings: list[str], dest: str, names: Sequence[str],
                 **kwargs: Any) -> None:
        super().__init__(option_strings, dest, **kwargs)
        # Open choices (plugin laws) stay open: looked up when a name is given, not now.
        self.names = names if isinstance(names, OpenChoices) else tuple(names)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        out = [v for text in values for v in text.split(',') if v]
        bad = [v for v in out if v not in self.names]
        why = (self.names.refusal(bad[0]) if bad and isinstance(self.names, OpenChoices)
               else None)
        if why:
            parser.error('argument %s: %s' % (option_string, why))
        if bad or not out:
            parser.error('argument %s: invalid choice: %r (choose from %s)'
                         % (option_string, ','.join(bad or values), ', '.join(self.names)))
        setattr(namespace, self.dest, out)


def add_laws(parser: argparse.ArgumentParser, choices: Sequence[str],
             default: Sequence[str]) -> argparse.Action:
    """
    ``--laws LAW ...``: the guidance laws to run (space- or comma-separated).

    ``choices`` may be open (:class:`ship_common.params.OpenChoices`: the built-in laws and
    those plugins register); the help lists the fixed ones, so it does not depend on what is
    installed.
    """
    fixed = fixed_choices(choices) or ()
    plugins = (' or a law a package registers (entry points vf_guidance.laws)'
               if isinstance(choices, OpenChoices) else '')
    act = parser.add_argument('--laws', nargs='+', action=_Names, names=choices,
                              default=list(default), metavar='LAW',
                              help='guidance laws, of %s%s (default: %s)'
                              % (', '.join(fixed), plugins,
                                 ('all built-in' if plugins else 'all') if tuple(default) == fixed
                                 else ' '.join(default)))
    return _mark(act, 'laws')


SHIP_HELP = 'ship name (config/ships/NAME.yaml) or a YAML path'


def add_ship(parser: argparse.ArgumentParser, what: str = 'every run',
             default: str | None = None) -> argparse.Action:
    """``--ship NAME``: the ship file of ``what`` (its hull, actuators and autopilot gains)."""
    act = parser.add_argument('--ship', default=default, metavar='NAME',
                              help='%s: the hull, actuator limits and autopilot gains of %s%s'
                              % (SHIP_HELP, what, _default_note(default or "the scenario's")))
    return _mark(act, 'ship')


def add_geodetic(parser: argparse.ArgumentParser,
                 what: str) -> tuple[argparse.Action, argparse.Action]:
    """
    ``--geodetic`` (``what`` are latitude, longitude pairs) and ``--datum LAT,LON[,ALT]``.

    The datum is parsed by :func:`datum_from_text` (``args.datum``: a Datum or None).
    """
    geo = parser.add_argument('--geodetic', action='store_true',
                              help='%s are (latitude, longitude) pairs [deg], WGS 84, placed '
                              'in map about --datum (ship_common.geodesy)' % what)
    datum = parser.add_argument('--datum', type=_datum_type, default=None,
                                metavar='LAT,LON[,ALT]',
                                help='origin of map [deg, deg, m above the ellipsoid] for '
                                '--geodetic (default: the datum of --scenario or of the file)')
    return _mark(geo, 'geodetic'), _mark(datum, 'datum')


def datum_from_text(text: str) -> Any:
    """Parse ``LAT,LON[,ALT]`` into a :class:`ship_common.geodesy.Datum` (ParameterError)."""
    from ship_common.geodesy import Datum
    parts = [p.strip() for p in text.split(',')]
    if len(parts) not in (2, 3):
        raise ParameterError('datum', 'expected LAT,LON or LAT,LON,ALT, got %r' % text)
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ParameterError('datum', 'numbers expected, got %r' % text) from None
    return Datum(*values)


def _datum_type(text: str) -> Any:
    try:
        return datum_from_text(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def number(spec: Spec, integer: bool = False) -> Callable[[str], float]:
    """Argparse type: a number checked against ``spec`` (finite, in range; whole if asked)."""
    def parse(text: str) -> float:
        try:
            if integer:
                try:
                    value = int(text)
                except ValueError:
                    raise ParameterError('', 'must be a whole number, got %r' % text) from None
                return int(number_from_text('', str(value), spec))
            return number_from_text('', text, spec)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(exc.reason) from None
    return parse
