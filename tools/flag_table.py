"""
The tools' flags, from their parsers: the generated blocks of docs/tools.md.

A developer tool, not part of the product. Every command-line tool of the suite (a console
script of ``src/*/setup.py`` that is not a ``*_node``) builds its parser in a function
``build_parser()`` of its module; this imports each one and writes, between the markers of
docs/tools.md,

* ``tool-list``: one line per tool (its package and the first line of its description);
* ``vocabulary``: the concepts of :data:`ship_common.cli.CONCEPTS`, the tools that take each
  and the old spellings still accepted (hidden aliases, found in the parsers);
* ``flags``: every visible option of every tool (flag, argument, help, default), hidden
  deprecated aliases left out.

    scripts/with_env.sh python tools/flag_table.py --write    # after changing a parser
    scripts/with_env.sh python tools/flag_table.py --check    # exit 1 when a block is stale

test/test_flag_table.py runs the check and the vocabulary rules (docs/tools.md).
"""

import argparse
import glob
import importlib
import os
import re
import sys
from typing import Any

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, 'docs', 'tools.md')
#: Console scripts that are not in the table: bag_losses moves to tools/ (a developer tool).
SKIP = ('bag_losses',)
ENTRY = re.compile(r"'(\w+) = ([\w.]+):main'")
BLOCK = re.compile(r'(<!-- BEGIN GENERATED: ([\w-]+) -->\n)(.*?)(<!-- END GENERATED: \2 -->)',
                   re.S)


def tools() -> list[tuple[str, str, str]]:
    """Return (tool, package, module) of every command-line tool, by package then setup order."""
    out = []
    for setup in sorted(glob.glob(os.path.join(ROOT, 'src', '*', 'setup.py'))):
        package = os.path.basename(os.path.dirname(setup))
        with open(setup, encoding='utf-8') as f:
            for name, module in ENTRY.findall(f.read()):
                if not name.endswith('_node') and name not in SKIP:
                    out.append((name, package, module))
    return out


def parsers() -> list[tuple[str, str, argparse.ArgumentParser]]:
    """Return (tool, package, parser) of every tool, each from its module's build_parser()."""
    return [(name, package, importlib.import_module(module).build_parser())
            for name, package, module in tools()]


def hidden_aliases(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """Return the hidden old spellings of a parser (ship_common.cli aliases)."""
    return [a for a in parser._actions
            if a.help is argparse.SUPPRESS and hasattr(a, 'new') and hasattr(a, 'old_form')]


def visible(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """Return the options and positionals a user sees in --help (no -h, no hidden alias)."""
    return [a for a in parser._actions
            if a.help is not argparse.SUPPRESS and not isinstance(a, argparse._HelpAction)]


def expand_help(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    """Return an action's help as --help prints it (%(default)s and the like filled in)."""
    params = dict(vars(action), prog=parser.prog)
    params = {k: getattr(v, '__name__', v) for k, v in params.items()
              if v is not argparse.SUPPRESS}
    if params.get('choices') is not None:
        params['choices'] = ', '.join(str(c) for c in params['choices'])
    return (action.help or '') % params


def argument(action: argparse.Action) -> str:
    """Return what an option takes (``NAME ...``), or '' for a switch."""
    if action.nargs == 0:
        return ''
    if action.metavar is not None:
        one = action.metavar
    elif action.choices is not None:
        one = '{%s}' % ','.join(str(c) for c in action.choices)
    else:
        one = action.dest.upper() if action.option_strings else action.dest
    forms = {None: one, '?': '[%s]' % one, '*': '[%s ...]' % one, '+': '%s ...' % one}
    if action.nargs in forms:
        return forms[action.nargs]
    return ' '.join([one] * int(action.nargs))


def default(action: argparse.Action) -> str:
    """Return an option's default as text ('' for none; ``required``)."""
    if getattr(action, 'needed', False) or (action.required and action.nargs not in ('?', '*')):
        return 'required'
    value: Any = action.default
    if value is None or value is False or value is argparse.SUPPRESS or action.nargs == 0:
        return ''
    if isinstance(value, (list, tuple)):       # as it is typed: NAME ... or V,...
        return (',' if ',' in (action.metavar or '') else ' ').join(str(v) for v in value)
    return str(value)


def _cell(text: str) -> str:
    return ' '.join(text.replace('|', '\\|').split())


def _code(text: str) -> str:
    return '`%s`' % text if text else ''


def tool_list(found: list[tuple[str, str, argparse.ArgumentParser]]) -> str:
    """Return the one-line-per-tool table: tool, package, what it does."""
    rows = ['| tool | package | what it does |', '|---|---|---|']
    rows += ['| `%s` | %s | %s |' % (name, package, _cell(parser.description or ''))
             for name, package, parser in found]
    return '\n'.join(rows)


def vocabulary(found: list[tuple[str, str, argparse.ArgumentParser]]) -> str:
    """Return the vocabulary table: concept, flag, meaning, tools, old spellings."""
    from ship_common.cli import CONCEPTS
    users: dict[str, list[str]] = {c: [] for c in CONCEPTS}
    old: dict[str, dict[str, list[str]]] = {c: {} for c in CONCEPTS}
    for name, _, parser in found:
        for a in visible(parser):
            if getattr(a, 'concept', None) in users:
                users[a.concept].append(name)
        for a in hidden_aliases(parser):
            old[a.new.concept].setdefault(a.old_form, []).append(name)
    rows = ['| flag | meaning | tools | old spelling, still accepted with a deprecation line |',
            '|---|---|---|---|']
    for concept, (form, meaning) in CONCEPTS.items():
        spellings = ', '.join('`%s` (%s)' % (o, ', '.join(tools))
                              for o, tools in old[concept].items())
        rows.append('| `%s` | %s | %s | %s |'
                    % (form, meaning, ', '.join(users[concept]), spellings))
    return '\n'.join(rows)


def flags(found: list[tuple[str, str, argparse.ArgumentParser]]) -> str:
    """Return the flag table: tool, flag, argument, help, default."""
    rows = ['| tool | flag | argument | help | default |', '|---|---|---|---|---|']
    for name, _, parser in found:
        for a in visible(parser):
            flag = ', '.join(a.option_strings) or '(positional)'
            rows.append('| `%s` | %s | %s | %s | %s |' % (
                name, _code(flag) if a.option_strings else flag, _code(argument(a)),
                _cell(expand_help(parser, a)), _code(_cell(default(a)))))
    return '\n'.join(rows)


def blocks() -> dict[str, str]:
    """Return the generated blocks by name."""
    found = parsers()
    return {'tool-list': tool_list(found), 'vocabulary': vocabulary(found), 'flags': flags(found)}


def regenerate(text: str, made: dict[str, str]) -> str:
    """Return ``text`` with the blocks of ``made`` remade (the other blocks unchanged)."""
    def repl(m: re.Match) -> str:
        if m.group(2) not in made:
            return m.group(0)
        return m.group(1) + made[m.group(2)] + '\n' + m.group(4)
    return BLOCK.sub(repl, text)


def stale(path: str = DOC) -> list[str]:
    """Return the names of the blocks of ``path`` that differ from the parsers (or are missing)."""
    with open(path, encoding='utf-8') as f:
        text = f.read()
    made = blocks()
    have = {m.group(2): m.group(3) for m in BLOCK.finditer(text)}
    return [n for n in made if have.get(n) != made[n] + '\n']


def main(argv: list[str] | None = None) -> int:
    """Entry point: ``--write`` the blocks of docs/tools.md, or ``--check`` them."""
    ap = argparse.ArgumentParser(prog='flag_table', description=__doc__.split('\n')[1])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument('--check', action='store_true', help='exit 1 if a block is stale')
    mode.add_argument('--write', action='store_true', help='rewrite the generated blocks')
    args = ap.parse_args(argv)
    if args.check:
        bad = stale()
        for name in bad:
            print('flag_table: stale block %s in %s (run: python tools/flag_table.py --write)'
                  % (name, os.path.relpath(DOC, ROOT)), file=sys.stderr)
        return 1 if bad else 0
    with open(DOC, encoding='utf-8') as f:
        text = f.read()
    new = regenerate(text, blocks())
    if new != text:
        with open(DOC, 'w', encoding='utf-8') as f:
            f.write(new)
        print('flag_table: wrote %s' % os.path.relpath(DOC, ROOT))
    return 0


if __name__ == '__main__':
    sys.exit(main())
