"""
The recorder is ready only when every per-step publisher reports it matched every subscription.

In-process: the recorder and a stand-in for the suite's nodes whose per-step publishers are
``fast_publisher`` (each node reports its matched counts on /step_matched). The recorder says
/recorder_ready once all of them have matched it, and not while one topic has no publisher.
"""

import json

from std_msgs.msg import Bool, String

from ship_bags.bag_recorder import BagRecorder, PER_STEP, TOPICS
from ship_bags.cdr import message_class
from ship_ros.node_support import fast_publisher, LATCHED, MATCHED_TOPIC
from ship_testing.node_harness import RosHarness


def test_ready_once_every_per_step_publisher_has_matched_the_recorder(tmp_path):
    out = str(tmp_path / 'bag')
    with RosHarness(lambda context, parameter_overrides: BagRecorder(
            out, None, True, context=context)) as h:
        ready = h.listen(Bool, '/recorder_ready', LATCHED)
        reports = h.listen(String, MATCHED_TOPIC, LATCHED)
        # Every per-step topic but the last: not ready, and the recorder says what it lacks.
        pubs = {t: fast_publisher(h.probe, message_class(TOPICS[t][0]), t) for t in PER_STEP[:-1]}
        assert h.spin_until(lambda: any(t in json.loads(r.data)['matched'] for r in reports
                                        for t in pubs), 30.0)
        assert h.spin_until(lambda: all(p.get_subscription_count() >= 1
                                        for p in pubs.values()), 30.0)
        h.node.check_ready()
        assert not h.node.ready
        assert any(PER_STEP[-1] in m for m in h.node.unmatched())
        pubs[PER_STEP[-1]] = fast_publisher(h.probe, message_class(TOPICS[PER_STEP[-1]][0]),
                                            PER_STEP[-1])
        assert h.spin_until(lambda: ready and ready[-1].data, 30.0)
        assert h.node.unmatched() == []
        # A report of the probe node names every topic with the recorder matched.

        def full(r):
            rep = json.loads(r.data)
            return rep['node'] == '/test_probe' and all(rep['matched'].get(t, 0) >= 1
                                                        for t in PER_STEP)
        assert h.spin_until(lambda: any(full(r) for r in reports), 30.0)
