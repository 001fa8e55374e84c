"""The registry of topics and nodes says what the nodes' code does (ship_common.registry)."""

import os
import re

import pytest

from ship_common import registry

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PUBLISHERS = {
    'ship_sim': 'src/ship_sim/ship_sim/node.py',
    'waypoint_manager': 'src/waypoint_manager/waypoint_manager/node.py',
    'vf_guidance': 'src/vf_guidance/vf_guidance/node.py',
    'heading_autopilot': 'src/heading_autopilot/heading_autopilot/node.py',
    'bag_recorder': 'src/ship_bags/ship_bags/bag_recorder.py',
    'live_view': 'src/ship_bringup/ship_bringup/live_view.py',
}
# fast_publisher(self, Type, 'topic' ...) or self.create_publisher(Type, 'topic', QOS): relative
# names (the registry's are absolute: /topic)
PUB_RE = re.compile(r"(fast_publisher\(self, |create_publisher\()\w+, '/?(\w+)'(, (\w+))?")


def published_by_code() -> dict[str, tuple[str, bool]]:
    out = {}
    for node, rel in PUBLISHERS.items():
        with open(os.path.join(ROOT, rel), encoding='utf-8') as f:
            text = f.read()
        for m in PUB_RE.finditer(text):
            out['/' + m.group(2)] = (node, m.group(4) == 'LATCHED')
    return out


def test_every_published_topic_is_registered_with_its_publisher_and_durability():
    code = published_by_code()
    assert len(code) >= 11
    for name, (node, latched) in code.items():
        spec = registry.topic(name)
        assert spec.publisher == node, name
        assert spec.latched == latched, name


def test_every_registered_topic_with_a_publisher_is_published_by_it():
    code = published_by_code()
    for spec in registry.TOPICS:
        if spec.publisher:
            assert code.get(spec.name, ('?',))[0] == spec.publisher, spec.name


def test_columns_are_float64_topics_and_unknown_names_are_refused():
    for topic, column in registry.float_columns().items():
        assert registry.topic(topic).type_name == 'std_msgs/msg/Float64'
        assert column
    assert registry.float_columns()['/rudder_cmd'] == 'delta_c'
    assert '/recorder_ready' not in {t.name for t in registry.recorded_topics()}
    assert registry.per_step_topics()[:2] == ('/clock', '/odom')
    with pytest.raises(KeyError, match='/odometry is not a topic'):
        registry.topic('/odometry')
    with pytest.raises(KeyError, match='autopilot is not a node'):
        registry.node('autopilot')


@pytest.mark.parametrize('spec', registry.NODES, ids=lambda n: n.name)
def test_every_node_is_an_entry_point_of_its_package(spec):
    with open(os.path.join(ROOT, 'src', spec.package, 'setup.py'), encoding='utf-8') as f:
        assert "'%s = " % spec.executable in f.read()
    assert spec.name in registry.STOP_ORDER
