"""
Every state has every answer, or the bag says which (issue 15): completeness, first sequence
numbers, and the recorder's start on a repeated first state (pure helpers).
"""

from ship_bags.placement import FirstState, PASS, StepPlacer
from lockstep_data import arrivals, lockstep_publications, STEP
from ship_common.registry import answer_topics, repeated_topics, step_topics


def placer():
    return StepPlacer(answers=answer_topics(), after_step=step_topics())


def run(events, p=None):
    p = p or placer()
    written = []
    for topic, src, stamp, seq, data in events:
        written += p.on_message(topic, src, data, stamp, seq)
    written += p.finish()
    return p, written


def test_every_state_with_every_answer_is_exact_in_any_arrival_order():
    pubs = lockstep_publications(200)
    for seed in range(3):
        p, written = run(arrivals(pubs, seed))
        assert p.exact(), p.report()
        assert p.report()['missing'] == {} and p.report()['extra'] == {}
        assert len(written) == len(pubs)


def test_a_gap_is_named_with_topic_count_and_time_range():
    pubs = [e for e in lockstep_publications(100)
            if not (e[0] == '/heading_ref' and 10 <= e[3] - 1 <= 12)]
    p, _ = run(arrivals(pubs, 1))
    rep = p.report()
    assert not p.exact()
    assert rep['lost'] == {'/heading_ref': 3}
    assert rep['missing'] == {'/heading_ref': {'count': 3, 'first_ns': 10 * STEP,
                                               'last_ns': 12 * STEP}}


def test_the_first_sequence_number_counts():
    # A reader the writer matched late sees sequence 14 first: 13 were lost before it.
    pubs = [e for e in lockstep_publications(100)
            if not (e[0] in ('/heading_ref', '/cross_track_error') and e[3] <= 13)]
    p, _ = run(arrivals(pubs, 2))
    rep = p.report()
    assert not p.exact()
    assert rep['lost_before_first'] == {'/heading_ref': 13, '/cross_track_error': 13}
    assert rep['missing']['/heading_ref'] == {'count': 13, 'first_ns': 0,
                                              'last_ns': 12 * STEP}


def test_the_last_answers_missing_are_named():
    # No later message shows a sequence gap: only the per-state check sees them.
    pubs = [e for e in lockstep_publications(100) if not (e[0] == '/rudder_cmd' and e[3] > 60)]
    p, _ = run(arrivals(pubs, 3))
    rep = p.report()
    assert rep['lost'] == {} and not p.exact()
    assert rep['missing'] == {'/rudder_cmd': {'count': 40, 'first_ns': 60 * STEP,
                                              'last_ns': 99 * STEP}}


def test_the_step_topic_is_not_wanted_after_the_last_state():
    pubs = [e for e in lockstep_publications(20) if not (e[0] == '/shaft_speed' and e[3] == 20)]
    p, _ = run(pubs)
    assert p.exact(), p.report()


def test_a_state_lost_on_odom_shows_as_two_answers_at_the_state_before():
    pubs = [e for e in lockstep_publications(30)
            if not (e[0] in ('/odom', '/clock') and e[3] == 30)]
    p, _ = run(pubs)
    rep = p.report()
    assert not p.exact()
    assert rep['extra']['/rudder_cmd'] == {'count': 1, 'first_ns': 28 * STEP,
                                           'last_ns': 28 * STEP}


def first_state_run(events):
    """Feed events through FirstState into a lockstep placer, as the recorder does."""
    first = FirstState(repeated_topics())
    p = placer()
    written = []

    def act(actions):
        out = []
        for place, (t, s, d, st, q) in actions:
            if place:
                out += p.on_message(t, s, d, st, q)
            else:
                p.note_sequence(t, q)
        return out
    for topic, src, stamp, seq, data in events:
        written += act(first.on_message(topic, src, data, stamp, seq))
    written += act(first.give_up())
    written += p.finish()
    return first, p, written


def test_repeats_of_the_first_state_give_one_copy_and_an_exact_bag():
    # The watchdog sent state 0 three times; round 1 reached the recorder without the
    # guidance's answers.
    pubs = lockstep_publications(50, rounds=3)
    events = [e for e in pubs if not (e[0] in ('/heading_ref', '/cross_track_error')
                                      and e[3] == 1)]
    for seed in range(3):
        first, p, written = first_state_run(arrivals(events, seed))
        assert first.phase == PASS
        assert p.exact(), p.report()
        at0 = sorted(t for t, log, _ in written if log == 0 and t in repeated_topics())
        assert at0 == sorted(repeated_topics())       # one copy of each, state 0's
        assert first.dropped['/odom'] == 2 and first.dropped['/rudder_cmd'] == 2
        odom_logs = sorted(log for t, log, _ in written if t == '/odom')
        assert odom_logs == [k * STEP for k in range(50)]


def test_a_lagging_recorder_keeps_the_next_states_answers():
    # No repeats, but the recorder takes the guidance's topics in bursts far behind /odom:
    # a second /heading_ref is state 1's answer, not a repeat of state 0's.
    pubs = lockstep_publications(50)
    late = [e for e in pubs if e[0] in ('/heading_ref', '/cross_track_error')]
    rest = [e for e in pubs if e not in late]
    k = next(i for i, e in enumerate(rest) if e[0] == '/odom' and e[2] == STEP)
    events = rest[:k] + late[:10] + rest[k:] + late[10:]
    first, p, written = first_state_run(events)
    assert p.exact(), p.report()
    assert sum(first.dropped.values()) == 0
    assert len(written) == len(pubs)


def test_a_first_state_without_an_answer_leaves_the_loss_named():
    pubs = lockstep_publications(50)
    events = [e for e in pubs if not (e[0] == '/heading_ref' and e[3] == 1)]
    first, p, _ = first_state_run(events)
    assert first.phase == PASS
    rep = p.report()
    assert not p.exact()
    assert rep['lost_before_first'] == {'/heading_ref': 1}
    assert rep['missing'] == {'/heading_ref': {'count': 1, 'first_ns': 0, 'last_ns': 0}}
