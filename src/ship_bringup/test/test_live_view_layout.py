"""docs/foxglove_layout.json: a layout for the live view, of channels the live view serves."""

import json
import os

from ship_common.registry import recorded_topics

LAYOUT = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'docs',
                      'foxglove_layout.json')


def _panels(node):
    if isinstance(node, str):
        return [node]
    return _panels(node['first']) + _panels(node['second'])


def test_the_layout_shows_the_ship_the_path_y_e_and_the_rudder():
    with open(LAYOUT, encoding='utf-8') as f:
        layout = json.load(f)
    config = layout['configById']
    assert sorted(_panels(layout['layout'])) == sorted(config)      # every panel placed
    served = {t.name for t in recorded_topics()} | {'/scene'}
    three_d = config['3D!ship']
    assert three_d['followTf'] == 'base_link'
    assert {'/scene', '/path'} <= set(three_d['topics']) <= served
    plotted = [p['value'].split('.')[0] for k, c in config.items() if k.startswith('Plot!')
               for p in c['paths']]
    assert {'/cross_track_error', '/rudder_cmd', '/rudder_angle'} <= set(plotted)
    assert set(plotted) <= served
