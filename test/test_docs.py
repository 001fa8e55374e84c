"""The README and docs/: short, self-contained, links that resolve, tables generated from code."""

import os
import re
import subprocess

import pytest

from ship_lab import doc_tables

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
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
