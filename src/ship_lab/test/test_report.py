"""The study reports (ship_lab.report): every outcome and failed run named, every figure loads."""

import base64
import io
import re
import shutil
import subprocess

import matplotlib.image
import pytest

from ship_lab import report
from ship_lab.campaign import html_report, OUTCOMES, plot_failure_map, plot_kpis

#: Runs ending in every outcome, and one of a kind this build does not know.
KINDS = list(OUTCOMES) + ['from_a_newer_worker']


def _rows():
    rows = []
    for i, outcome in enumerate(KINDS):
        done = outcome.startswith('completed')
        rows.append({
            'run': i, 'guidance_law': ('vector_field', 'los')[i % 2], 'outcome': outcome,
            'reason_kind': outcome if not done else 'completed', 'complete': done,
            'reason': '' if done else 'reason <%d> & why' % i,
            'current_speed': 0.1 * (i % 4), 'current_direction_deg': 45.0 * i,
            'cte_rms_after_approach_m': 1.0 + i if done else None, 'cte_max_m': 2.0 + i,
            'time_to_complete_s': 100.0 + i if done else None,
            'rudder_rate_mean_abs_deg_s': 0.5})
    return rows


def _campaign_page(tmp_path):
    rows = _rows()
    figures = [str(tmp_path / 'failure_map.png'), str(tmp_path / 'kpis_per_law.png')]
    plot_failure_map(rows, figures[0])
    plot_kpis(rows, figures[1])
    info = report.run_info('campaign', ['spec.yaml', '--out', 'x y'], runs=len(rows))
    page = html_report('campaign: spec.yaml', info, 'base: paper_straight\n', rows,
                       ['current_speed', 'current_direction_deg'], figures)
    return rows, report.write(str(tmp_path), page)


def test_the_page_names_every_outcome_present_and_every_failed_run(tmp_path):
    rows, path = _campaign_page(tmp_path)
    text = open(path, encoding='utf-8').read()
    for kind in KINDS:
        assert '<th>%s</th>' % kind in text      # a column of the outcome counts
    for r in rows:
        if r['outcome'] != 'completed_on_path':
            # Its row: run number, axis values, outcome, reason kind and reason, escaped.
            assert ('<tr><td class="num">%d</td><td class="num">%s</td><td class="num">%s</td>'
                    '<td>%s</td><td>%s</td><td>%s</td></tr>'
                    % (r['run'], r['current_speed'], r['current_direction_deg'],
                       r['outcome'], r['reason_kind'], report.esc(r['reason']))) in text
    assert 'Runs that did not complete on the path (%d of %d)' % (len(rows) - 1, len(rows)) \
        in text
    assert report.esc("campaign spec.yaml --out 'x y'") in text    # the command, as typed
    assert '<' not in re.sub(r'<[a-zA-Z/!][^>]*>', '', text)   # every '<' of a text escaped


def test_every_figure_is_an_embedded_png_that_decodes(tmp_path):
    _, path = _campaign_page(tmp_path)
    text = open(path, encoding='utf-8').read()
    uris = re.findall(r'<img src="data:image/png;base64,([^"]+)"', text)
    assert len(uris) == 2
    for data in uris:
        img = matplotlib.image.imread(io.BytesIO(base64.b64decode(data)), format='png')
        assert img.shape[0] > 100 and img.shape[1] > 100
    assert 'http' not in text.replace('http-equiv', '')   # nothing to fetch


def test_markdown_tables_lists_and_headings():
    html = report.markdown('### a & b\n\n| x | y |\n|---|---|\n| 1 | <2> |\n\n- one\n- two')
    assert html == ('<h4>a &amp; b</h4>\n<table>\n<tr><th>x</th><th>y</th></tr>\n'
                    '<tr><td class="num">1</td><td>&lt;2&gt;</td></tr>\n</table>\n'
                    '<ul><li>one</li><li>two</li></ul>')


CHROMIUM = shutil.which('chromium') or shutil.which('chromium-browser')

#: Appended to the page: writes, once loaded, each image's natural width into the DOM.
PROBE = ('<script>window.addEventListener("load", function () {'
         'var w = Array.prototype.map.call(document.images, function (i) {'
         'return i.complete ? i.naturalWidth : -1; });'
         'document.body.setAttribute("data-widths", w.join(","));});</script>')


@pytest.mark.skipif(CHROMIUM is None, reason='chromium is not installed (apt-get install '
                    'chromium): the page is not rendered by a browser here')
def test_chromium_renders_the_page_and_every_figure_loads(tmp_path):
    _, path = _campaign_page(tmp_path)
    probe = tmp_path / 'probe.html'
    probe.write_text(open(path, encoding='utf-8').read().replace('</body>', PROBE + '</body>'),
                     encoding='utf-8')
    dom = subprocess.run(
        [CHROMIUM, '--headless', '--no-sandbox', '--disable-gpu', '--virtual-time-budget=5000',
         '--dump-dom', probe.as_uri()], capture_output=True, text=True, timeout=120).stdout
    widths = re.search(r'data-widths="([^"]*)"', dom)
    assert widths is not None, dom[:500]
    assert [int(w) for w in widths.group(1).split(',')] == [
        matplotlib.image.imread(p).shape[1] for p in (tmp_path / 'failure_map.png',
                                                      tmp_path / 'kpis_per_law.png')]
