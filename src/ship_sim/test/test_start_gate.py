"""The sim's start gate (ship_sim.start_gate): phases, and what it says it waits for."""

from ship_sim.start_gate import (gate_step, GateInputs, GateSettings, GateState, RUNNING,
                                 SETTLING, WAITING, waiting_for)

READY = GateInputs(odom_subscribers=3, rudder_publishers=1, recorder_ready=True)


def test_waits_names_each_missing_piece():
    s = GateSettings(min_subscribers=3, wait_for_recorder=True)
    assert waiting_for(GateInputs(1, 0, False), s) == [
        '3 /odom subscribers (have 1)', 'a /rudder_cmd publisher (have none)',
        '/recorder_ready from the bag recorder']
    assert waiting_for(GateInputs(3, 1, False), GateSettings(wait_for_recorder=False)) == []
    assert waiting_for(GateInputs(0, 0, False), GateSettings(lockstep=False)) == []


def test_lockstep_waits_then_settles_for_the_delay_then_runs():
    s = GateSettings(min_subscribers=3, start_delay=0.5)
    st = gate_step(GateState(), 10.0, GateInputs(2, 1, False), s)
    assert st == GateState(WAITING, 0.0)
    st = gate_step(st, 11.0, READY, s)
    assert st == GateState(SETTLING, 11.0)
    # a subscriber leaving while settling does not hold the start
    st = gate_step(st, 11.4, GateInputs(0, 0, False), s)
    assert st.phase == SETTLING
    st = gate_step(st, 11.5, GateInputs(0, 0, False), s)
    assert st == GateState(RUNNING, 11.5)
    assert gate_step(st, 99.0, GateInputs(0, 0, False), s) == st


def test_zero_delay_starts_on_the_first_ready_tick_and_realtime_needs_no_graph():
    assert gate_step(GateState(), 5.0, READY, GateSettings(start_delay=0.0)).phase == RUNNING
    rt = GateSettings(lockstep=False, start_delay=1.0)
    st = gate_step(GateState(), 2.0, GateInputs(0, 0, False), rt)
    assert st == GateState(SETTLING, 2.0)
    assert gate_step(st, 2.9, GateInputs(0, 0, False), rt).phase == SETTLING
    assert gate_step(st, 3.0, GateInputs(0, 0, False), rt).phase == RUNNING


def test_a_sim_publishing_the_gnss_also_waits_for_the_adapter():
    gnss = GateSettings(gnss=True)
    ready = GateInputs(3, 1, False)
    assert waiting_for(ready, gnss) == ['a /fix subscriber, the navsat_adapter (have none)']
    assert waiting_for(GateInputs(3, 1, False, fix_subscribers=1), gnss) == []
    assert waiting_for(ready, GateSettings()) == []
