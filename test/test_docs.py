"""The README and docs/: short, self-contained, links that resolve, tables generated from code."""

import importlib.util
import os
import re
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _load_doc_tables():
    """Import tools/doc_tables.py, a developer tool outside every package, by its path."""
    spec = importlib.util.spec_from_file_location(
        'doc_tables', os.path.join(ROOT, 'tools', 'doc_tables.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


doc_tables = _load_doc_tables()
LINK = re.compile(r'\[[^\]]*\]\(([^)\s]+)\)')
HEADING = re.compile(r'^#+\s+(.*?)\s*$', re.M)


def markdown_files() -> list[str]:
    return doc_tables.markdown_files(ROOT)


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to dashes."""
    text = re.sub(r'[^\w\- ]', '', heading.strip().lower().replace('`', ''))
    return text.replace(' ', '-')


def tracked_files() -> list[str]:
    out = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip('not a git checkout')
    return [f for f in out.stdout.splitlines() if os.path.isfile(os.path.join(ROOT, f))]


def test_every_shipped_scenario_is_in_the_table_of_scenarios():
    folder = os.path.join(ROOT, 'config', 'scenarios')
    shipped = {os.path.splitext(f)[0] for f in os.listdir(folder) if f.endswith('.yaml')}
    with open(os.path.join(ROOT, 'docs', 'scenarios.md'), encoding='utf-8') as f:
        listed = set(re.findall(r'^\| `([a-z0-9_]+)` \|', f.read(), re.M))
    assert shipped - listed == set()


def test_readme_is_short():
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as f:
        assert len(f.read().splitlines()) <= 150


def test_there_is_a_doc_per_concern():
    assert len(markdown_files()) >= 8


@pytest.mark.parametrize('path', markdown_files(), ids=lambda p: os.path.relpath(p, ROOT))
def test_every_relative_link_resolves(path):
    with open(path, encoding='utf-8') as f:
        text = f.read()
    for target in LINK.findall(text):
        if re.match(r'^[a-z]+:', target):       # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition('#')
        dest = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part \
            else path
        assert os.path.exists(dest), '%s links to %s, which does not exist' % (path, target)
        assert dest.startswith(ROOT + os.sep), '%s links outside the repository' % path
        if anchor and dest.endswith('.md'):
            with open(dest, encoding='utf-8') as f:
                anchors = {slug(h) for h in HEADING.findall(f.read())}
            assert anchor in anchors, '%s: no heading #%s in %s' % (path, anchor, dest)


def test_the_generated_tables_equal_what_the_code_makes():
    assert doc_tables.stale_blocks(ROOT) == []


def test_no_file_points_outside_the_repository():
    outside = ('shared/', 'DESIGN.md', 'esso_osaka_model.md', 'STYLE.md')
    bad = []
    for rel in tracked_files():
        if rel.endswith(('.png', '.mcap', '.lock')) or rel == 'test/test_docs.py':
            continue
        try:
            with open(os.path.join(ROOT, rel), encoding='utf-8') as f:
                text = f.read()
        except UnicodeDecodeError:
            continue
        bad += ['%s: %s' % (rel, w) for w in outside if w in text]
    assert bad == []


def test_no_package_holds_more_than_30_percent_of_the_python_lines():
    lines: dict[str, int] = {}
    for rel in tracked_files():
        if rel.startswith('src/') and rel.endswith('.py'):
            pkg = rel.split('/')[1]
            with open(os.path.join(ROOT, rel), encoding='utf-8') as f:
                lines[pkg] = lines.get(pkg, 0) + len(f.read().splitlines())
    total = sum(lines.values())
    assert total > 0
    assert {p: n for p, n in lines.items() if n > 0.3 * total} == {}


#: The most lines a doc may have: past it, split it by concern.
MAX_DOC_LINES = 400
#: What marks a lab notebook rather than a spec or a guide: an issue number, an acceptance
#: criterion, a time of day in UTC (one, or a span).
NOTEBOOK = re.compile(r'\bissues? #?\d+|Done[- ]when|\b\d\d:\d\d(-\d\d:\d\d)? UTC', re.I)
HEX = re.compile(r'\b[0-9a-f]{7,40}\b')
#: The one doc that may name commits: measurements keep the code they measured.
MAY_NAME_COMMITS = ('docs/benchmarks.md',)


def commit_abbreviations() -> set[str]:
    """Return the abbreviated id of every commit of the checkout (empty without .git)."""
    if not os.path.exists(os.path.join(ROOT, '.git')):
        return set()
    out = subprocess.run(['git', 'log', '--all', '--format=%h %H'], cwd=ROOT,
                         capture_output=True, text=True)
    if out.returncode != 0:
        return set()
    return set(out.stdout.split())


def names_a_commit(token: str, commits: set[str]) -> bool:
    """Whether ``token`` (7-40 hex digits) is a prefix of a commit id of the repository."""
    return token in commits or any(c.startswith(token) for c in commits if len(c) == 40)


@pytest.mark.parametrize('path', markdown_files(), ids=lambda p: os.path.relpath(p, ROOT))
def test_every_doc_is_at_most_400_lines(path):
    with open(path, encoding='utf-8') as f:
        n = len(f.read().splitlines())
    assert n <= MAX_DOC_LINES, '%s has %d lines: split it by concern' % (path, n)


@pytest.mark.parametrize('path', markdown_files(), ids=lambda p: os.path.relpath(p, ROOT))
def test_docs_are_specs_and_guides_not_a_notebook(path):
    rel = os.path.relpath(path, ROOT)
    commits = set() if rel in MAY_NAME_COMMITS else commit_abbreviations()
    bad = []
    with open(path, encoding='utf-8') as f:
        for n, line in enumerate(f, 1):
            bad += ['%s:%d: %s' % (rel, n, m.group(0)) for m in NOTEBOOK.finditer(line)]
            bad += ['%s:%d: commit %s' % (rel, n, t) for t in HEX.findall(line)
                    if names_a_commit(t, commits)]
    assert bad == []


def test_the_notebook_rules_catch_what_they_are_for():
    lines = ['see issue 15', 'Issues #3', 'Done when it passes', 'the Done-when item',
             'at 08:47 UTC', '05:08-05:12 UTC']
    assert all(NOTEBOOK.search(s) for s in lines)
    prose = ['the issue of speed', '08:47 sim time', 'a 1:100 model']
    assert not any(NOTEBOOK.search(s) for s in prose)
    commits = {'abc1234', 'abc1234' + '0' * 33}
    assert names_a_commit('abc1234', commits) and names_a_commit('abc12340', commits)
    assert not names_a_commit('deadbee', commits)


def test_the_readme_names_no_old_package():
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as f:
        assert 'mission_tools' not in f.read()


def test_the_history_is_in_the_changelog():
    assert os.path.isfile(os.path.join(ROOT, 'CHANGELOG.md'))
