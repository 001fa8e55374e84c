"""Placement of unstamped per-step messages under a lagging, lossy recorder (pure helper)."""

from lockstep_data import arrivals

from ship_bags.placement import StepPlacer

STEP = 100_000_000           # 0.1 s of sim time per step [ns]
#: (topic, publisher offset after the step's /odom [ns of source time]) in lockstep order
PER_STEP = (('/odom', 0), ('/clock', 2_000), ('/rudder_angle', 3_000), ('/shaft_speed', 4_000),
            ('/heading_ref', 150_000), ('/cross_track_error', 160_000),
            ('/path_reference', 170_000), ('/rudder_cmd', 300_000))


def publications(n):
    """What the nodes publish in n lockstep steps: (topic, src, stamp, seq, data)."""
    out = []
    for k in range(n):
        for topic, offset in PER_STEP:
            stamp = k * STEP if topic in ('/odom', '/clock', '/path_reference') else None
            out.append((topic, 1_000_000_000 + k * 1_000_000 + offset, stamp, k + 1,
                        b'%s %d' % (topic.encode(), k)))
    return out


def run(events):
    p = StepPlacer()
    written = []
    for topic, src, stamp, seq, data in events:
        written += p.on_message(topic, src, data, stamp, seq)
    written += p.finish()
    return p, written


def step_of(data):
    return int(data.split()[-1])


def test_bursts_in_any_cross_topic_order_are_placed_on_their_step():
    pubs = publications(300)
    for seed in range(5):
        p, written = run(arrivals(pubs, seed))
        assert len(written) == len(pubs)
        assert all(log == step_of(d) * STEP for _, log, d in written)
        assert p.exact() and p.report()['lost'] == {}


def test_a_lost_odom_is_placed_from_its_clock():
    # The SIGSTOP case: DDS dropped /odom 120 (the publisher's history had moved on) but its
    # /clock arrived. The step's answers belong to step 120, not 119.
    pubs = [e for e in publications(300) if not (e[0] == '/odom' and e[2] == 120 * STEP)]
    p, written = run(arrivals(pubs, 7))
    assert all(log == step_of(d) * STEP for _, log, d in written)
    rep = p.report()
    assert rep['lost'] == {'/odom': 1} and rep['recovered_from_clock_ns'] == [120 * STEP]
    assert rep['uncertain'] == {} and rep['holes_ns'] == [] and not p.exact()


def test_states_lost_on_both_topics_leave_a_hole_the_report_names():
    gone = {150, 151, 152}
    pubs = [e for e in publications(300)
            if not (e[0] in ('/odom', '/clock') and e[3] - 1 in gone)]
    p, written = run(arrivals(pubs, 3))
    rep = p.report()
    assert rep['lost'] == {'/odom': 3, '/clock': 3}
    assert rep['holes_ns'] == [(149 * STEP, 153 * STEP)]
    # Outside the hole every message is on its step; inside, the unstamped ones cannot be
    # told apart from the answers of the state before it (step 149): all four steps' are
    # counted (the stamped /path_reference still goes by its stamp).
    wrong = [(t, d) for t, log, d in written if log != step_of(d) * STEP]
    assert wrong and all(step_of(d) in gone for _, d in wrong)
    unstamped = ('/rudder_angle', '/shaft_speed', '/heading_ref', '/cross_track_error',
                 '/rudder_cmd')
    assert rep['uncertain'] == {t: 4 for t in unstamped}


def test_without_clock_a_lost_odom_is_a_hole():
    # Placed on /odom alone (today's recorder), the answers of a state whose /odom was lost
    # go to the step before; the sequence numbers tell, and the report names the hole.
    pubs = [e for e in publications(50) if not (e[0] == '/odom' and e[2] == 20 * STEP)]
    p, written = run([e for e in pubs if e[0] != '/clock'])
    wrong = {t for t, log, d in written if log != step_of(d) * STEP}
    assert wrong == {'/rudder_angle', '/shaft_speed', '/heading_ref', '/cross_track_error',
                     '/rudder_cmd'}
    rep = p.report()
    assert rep['lost'] == {'/odom': 1} and rep['holes_ns'] == [(19 * STEP, 21 * STEP)]
    assert rep['uncertain'] == {t: 2 for t in wrong}
