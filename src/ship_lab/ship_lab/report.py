"""
One self-contained HTML page per study (``report.html``): readable offline, no server.

The studies (compare_laws, campaign, convergence) build their page from these parts: what was
run (:func:`run_info`: the command line, the suite's version, the time), tables from rows
(:func:`table`) or from the Markdown the tools already print (:func:`markdown`), figures
embedded as PNG data URIs (:func:`figure`) and preformatted text. Every text is HTML-escaped
here, once; the page's style is inline, so the file is the whole report. Pure: no matplotlib
(the tools draw their PNGs and hand over the files), no network.
"""

import base64
import html
import os
import shlex
import sys
import time
from typing import Any, Iterable, Sequence

#: The page's style: inline, so the report needs no other file.
STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 75em; padding: 0 1em;
       color: #222; line-height: 1.35; }
h1 { font-size: 1.5em; border-bottom: 2px solid #446; padding-bottom: .2em; }
h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: .6em 0; font-size: .85em; }
th, td { border: 1px solid #bbb; padding: .2em .45em; text-align: left; vertical-align: top; }
th { background: #eef; }
tr:nth-child(even) td { background: #f8f8fb; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: .8em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .85em; color: #555; }
pre { background: #f4f4f4; padding: .5em; overflow-x: auto; font-size: .85em; }
.note { color: #555; font-size: .9em; }
"""


def esc(value: Any) -> str:
    """Return ``value`` as HTML text (None as an empty string)."""
    return '' if value is None else html.escape(str(value), quote=True)


def _is_number(text: str) -> bool:
    try:
        float(text.split(' ')[0])
    except ValueError:
        return False
    return True


def table(head: Sequence[str], rows: Iterable[Sequence[Any]], numbers: bool = True) -> str:
    """
    Return an HTML table: ``head`` the column titles, each row its cells (escaped).

    :param numbers: right-align the cells that start with a number
    """
    out = ['<table>', '<tr>' + ''.join('<th>%s</th>' % esc(h) for h in head) + '</tr>']
    for row in rows:
        cells = []
        for c in row:
            text = esc(c)
            cls = ' class="num"' if numbers and text and _is_number(text) else ''
            cells.append('<td%s>%s</td>' % (cls, text))
        out.append('<tr>' + ''.join(cells) + '</tr>')
    out.append('</table>')
    return '\n'.join(out)


def key_values(items: Iterable[tuple[str, Any]]) -> str:
    """Return a two-column table of (what, value)."""
    return table(('', ''), items, numbers=False).replace('<tr><th></th><th></th></tr>\n', '', 1)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip('|').split('|')]


def markdown(text: str) -> str:
    """
    Return the HTML of the tools' Markdown: pipe tables, ``#`` headings, ``-`` lists, text.

    Only what the tools write (their tables and notes), every text escaped; a line that is
    none of these is a paragraph.
    """
    out: list[str] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].rstrip()
        if line.startswith('|'):
            block = []
            while i < len(lines) and lines[i].startswith('|'):
                block.append(lines[i])
                i += 1
            body = [_cells(r) for r in block[1:]
                    if not set(r.replace('|', '').strip()) <= set('-: ')]
            out.append(table(_cells(block[0]), body))
            continue
        if line.startswith('- '):
            items = []
            while i < len(lines) and lines[i].startswith('- '):
                items.append('<li>%s</li>' % esc(lines[i][2:]))
                i += 1
            out.append('<ul>%s</ul>' % ''.join(items))
            continue
        if line.startswith('#'):
            level = min(len(line) - len(line.lstrip('#')) + 1, 4)
            out.append('<h%d>%s</h%d>' % (level, esc(line.lstrip('#').strip()), level))
        elif line:
            out.append('<p>%s</p>' % esc(line))
        i += 1
    return '\n'.join(out)


def png_data_uri(path: str) -> str:
    """Return the PNG file at ``path`` as a data URI."""
    with open(path, 'rb') as f:
        data = f.read()
    return 'data:image/png;base64,' + base64.b64encode(data).decode('ascii')


def figure(path: str, caption: str = '') -> str:
    """Return a figure with the PNG at ``path`` embedded and its caption (default: its name)."""
    name = os.path.basename(path)
    return ('<figure><img src="%s" alt="%s"><figcaption>%s</figcaption></figure>'
            % (png_data_uri(path), esc(name), esc(caption or name)))


def pre(text: str) -> str:
    """Return preformatted text."""
    return '<pre>%s</pre>' % esc(text)


def paragraph(text: str, note: bool = False) -> str:
    """Return a paragraph; ``note``: in the smaller, grey type of the notes."""
    return '<p%s>%s</p>' % (' class="note"' if note else '', esc(text))


def section(title: str, *parts: str) -> str:
    """Return a section: its heading and its parts (HTML already)."""
    return '<section><h2>%s</h2>\n%s\n</section>' % (esc(title), '\n'.join(p for p in parts if p))


def command_line(tool: str, argv: Sequence[str] | None) -> str:
    """Return the command line as typed (``argv`` None: this process's own arguments)."""
    args = list(sys.argv[1:] if argv is None else argv)
    return ' '.join(shlex.quote(a) for a in [tool] + args)


def version() -> str:
    """Return the suite's version: that of the ship_common package."""
    from ship_common import __version__
    return __version__


def run_info(tool: str, argv: Sequence[str] | None, **more: Any) -> list[tuple[str, Any]]:
    """Return what was run: the command line, the version, the time and ``more`` (in order)."""
    return ([('command', command_line(tool, argv)), ('suite version', version()),
             ('written', time.strftime('%Y-%m-%d %H:%M:%S %Z'))]
            + [(k.replace('_', ' '), v) for k, v in more.items()])


def page(title: str, info: Sequence[tuple[str, Any]], sections: Sequence[str]) -> str:
    """Return the whole page: its title, what was run, then the sections."""
    return ('<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            '<title>%s</title>\n<style>%s</style>\n</head>\n<body>\n<h1>%s</h1>\n%s\n%s\n'
            '</body>\n</html>\n' % (esc(title), STYLE, esc(title),
                                    section('What was run', key_values(info)),
                                    '\n'.join(sections)))


def write(out_dir: str, text: str, name: str = 'report.html') -> str:
    """Write the page into ``out_dir``; return its path."""
    path = os.path.join(out_dir, name)
    with open(path, 'w', encoding='utf-8') as f:
        f.write(text)
    return path
