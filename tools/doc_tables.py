"""
The tables of README.md and docs/ that code can produce, generated from the code.

A generated table sits between two markers in a Markdown file::

    <!-- BEGIN GENERATED: topics -->
    ...
    <!-- END GENERATED: topics -->

``python tools/doc_tables.py --write`` (``make docs``) rewrites every such block from its
source; ``--check`` (what ``test/test_docs.py`` runs) exits 1 and names the blocks that differ,
so a table cannot drift from the code. A developer tool, not part of any package: it imports
the installed packages, so run it through ``scripts/with_env.sh``. The sources:

* ``topics``, ``nodes``: :mod:`ship_common.registry`, the one list of topics and nodes;
* ``qos``: the QoS of each topic, from the same registry (``TopicSpec.qos``);
* ``parameters-<section>``: the parameter classes of a scenario section
  (:data:`ship_mission.suite_config.SECTION_CLASSES`), from their :class:`ship_common.params.Spec`;
* ``results``: the in-process runner (:func:`ship_mission.closed_loop.run_batch`) on the
  paper's scenarios and two more, with :func:`ship_mission.metrics.compute_metrics`.
"""

import argparse
import dataclasses
import glob
import math
import os
import re
import sys
from typing import Any, Callable

from ship_common import registry
from ship_common.params import fixed_choices

BLOCK = re.compile(r'(<!-- BEGIN GENERATED: ([\w-]+) -->\n)(.*?)(<!-- END GENERATED: \2 -->)',
                   re.S)
#: The scenarios of the results table, in its order.
RESULT_SCENARIOS = ('paper_straight', 'paper_curved', 'no_current', 'cross_current')
#: Blocks another generator makes: the tools' flags (tools/flag_table.py, which imports every
#: tool; test/test_flag_table.py checks them). Left as they are here, and not unknown.
ELSEWHERE = ('tool-list', 'vocabulary', 'flags')


def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ')


def topics_table() -> str:
    """Return the topic table: name, type, publisher, meaning, durability, per step."""
    rows = ['| topic | type | from | meaning | latched | per step |', '|---|---|---|---|---|---|']
    for t in registry.TOPICS:
        rows.append('| `%s` | %s | %s | %s | %s | %s |' % (
            t.name, t.type_name, t.publisher or 'every node', _cell(t.meaning),
            'yes' if t.latched else '', 'yes' if t.per_step else ''))
    return '\n'.join(rows)


def qos_table() -> str:
    """Return the QoS table: name, type, publisher, QoS of its endpoints."""
    rows = ['| topic | type | publisher | QoS |', '| --- | --- | --- | --- |']
    for t in registry.TOPICS:
        rows.append('| `%s` | `%s` | %s | %s |'
                    % (t.name, t.type_name, t.publisher or '-', t.qos()))
    return '\n'.join(rows)


def nodes_table() -> str:
    """Return the node table: name, ``ros2 run`` command, in start order."""
    rows = ['| node | `ros2 run` | stop order |', '|---|---|---|']
    for n in registry.NODES:
        order = registry.STOP_ORDER.index(n.name) + 1 if n.name in registry.STOP_ORDER else ''
        rows.append('| `%s` | `ros2 run %s %s` | %s |' % (n.name, n.package, n.executable,
                                                          order))
    return '\n'.join(rows)


def _default(v: Any) -> str:
    if isinstance(v, tuple):
        return '[%s]' % ', '.join(_default(x) for x in v)
    if isinstance(v, float):
        return '%g' % v
    return str(v)


def _range(spec: Any) -> str:
    if spec.choices:    # the project's own (a plugin law installed here is not listed)
        return ', '.join('`%s`' % c for c in fixed_choices(spec.choices))
    if spec.low is None and spec.high is None:
        return ''
    lo = '-inf' if spec.low is None else '%g' % spec.low
    hi = 'inf' if spec.high is None else '%g' % spec.high
    return '%s%s, %s%s' % ('(' if spec.low_open else '[', lo, hi, ')' if spec.high_open else ']')


def parameters_table(section: str) -> str:
    """Return the parameters of a scenario section: name, default, unit, range, meaning."""
    from ship_mission.suite_config import section_classes
    rows = ['| parameter | default | unit | range | meaning |', '|---|---|---|---|---|']
    for cls in section_classes(section):
        for f in dataclasses.fields(cls):
            spec = f.metadata.get('spec')
            if spec is None:
                continue
            meaning = spec.description + ('; read-only' if spec.read_only else '')
            rows.append('| `%s` | %s | %s | %s | %s |' % (
                f.name, _cell(_default(f.default)), spec.unit, _range(spec), _cell(meaning)))
    return '\n'.join(rows)


def _fmt(m: dict, key: str, fmt: str, scale: float = 1.0) -> str:
    v = m.get(key)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        return 'n/a'
    return fmt % (v * scale)


def results_table() -> str:
    """Return the in-process results of :data:`RESULT_SCENARIOS` (deterministic)."""
    from ship_mission.closed_loop import run_batch
    from ship_mission.metrics import compute_metrics
    from ship_mission.suite_config import load_config
    rows = ['| scenario | time to complete | y_e RMS / max after first approach '
            '| rudder saturated | mean rudder rate |', '|---|---|---|---|---|']
    for name in RESULT_SCENARIOS:
        m = compute_metrics(run_batch(load_config(name)))
        rows.append('| `%s` | %s s | %s m / %s m | %s %% | %s deg/s |' % (
            name, _fmt(m, 'time_to_complete_s', '%.1f'),
            _fmt(m, 'cte_rms_after_approach_m', '%.2f'),
            _fmt(m, 'cte_max_after_approach_m', '%.2f'),
            _fmt(m, 'rudder_saturated_share', '%.1f', 100.0),
            _fmt(m, 'rudder_rate_mean_abs_deg_s', '%.2f')))
    return '\n'.join(rows)


def generator(name: str) -> Callable[[], str] | None:
    """Return the function that makes block ``name``, or None for an unknown name."""
    if name == 'topics':
        return topics_table
    if name == 'nodes':
        return nodes_table
    if name == 'qos':
        return qos_table
    if name == 'results':
        return results_table
    if name.startswith('parameters-'):
        section = name[len('parameters-'):]
        return lambda: parameters_table(section)
    return None


def markdown_files(root: str) -> list[str]:
    """Return README.md, CHANGELOG.md and every docs/*.md below ``root``."""
    files = [os.path.join(root, 'README.md'), os.path.join(root, 'CHANGELOG.md')]
    files += sorted(glob.glob(os.path.join(root, 'docs', '*.md')))
    return [f for f in files if os.path.isfile(f)]


def regenerate(text: str, cache: dict[str, str]) -> tuple[str, list[str]]:
    """Return ``text`` with every generated block remade, and the names of unknown blocks."""
    unknown = []

    def repl(m: re.Match) -> str:
        name = m.group(2)
        if name in ELSEWHERE:
            return m.group(0)
        make = generator(name)
        if make is None:
            unknown.append(name)
            return m.group(0)
        if name not in cache:
            cache[name] = make()
        return m.group(1) + cache[name] + '\n' + m.group(4)
    return BLOCK.sub(repl, text), unknown


def stale_blocks(root: str) -> list[str]:
    """Return ``file: block`` for every generated block that differs from its source."""
    cache: dict[str, str] = {}
    out = []
    for path in markdown_files(root):
        with open(path, encoding='utf-8') as f:
            text = f.read()
        new, unknown = regenerate(text, cache)
        rel = os.path.relpath(path, root)
        out += ['%s: unknown block %s' % (rel, u) for u in unknown]
        if new != text:
            old_blocks = dict((m.group(2), m.group(3)) for m in BLOCK.finditer(text))
            new_blocks = dict((m.group(2), m.group(3)) for m in BLOCK.finditer(new))
            out += ['%s: %s' % (rel, k) for k in old_blocks if old_blocks[k] != new_blocks[k]]
    return out


def default_root() -> str:
    """Return the checkout this tool is in (the folder above tools/)."""
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv: list[str] | None = None) -> int:
    """Entry point: ``--check`` (exit 1 when a block is stale) or ``--write``."""
    ap = argparse.ArgumentParser(prog='doc_tables', description=__doc__.split('\n')[1])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument('--check', action='store_true', help='exit 1 if a block is stale')
    mode.add_argument('--write', action='store_true', help='rewrite every generated block')
    ap.add_argument('--root', default=None, help='the checkout (default: this source tree)')
    args = ap.parse_args(argv)
    root = args.root or default_root()
    if args.check:
        stale = stale_blocks(root)
        for s in stale:
            print('doc_tables: stale %s (run: python tools/doc_tables.py --write)' % s,
                  file=sys.stderr)
        return 1 if stale else 0
    cache: dict[str, str] = {}
    for path in markdown_files(root):
        with open(path, encoding='utf-8') as f:
            text = f.read()
        new, unknown = regenerate(text, cache)
        for u in unknown:
            print('doc_tables: %s: unknown block %s' % (path, u), file=sys.stderr)
        if new != text:
            with open(path, 'w', encoding='utf-8') as f:
                f.write(new)
            print('doc_tables: wrote %s' % os.path.relpath(path, root))
    return 0


if __name__ == '__main__':
    sys.exit(main())
