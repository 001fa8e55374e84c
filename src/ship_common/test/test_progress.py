"""The progress lines of the long tools: counts, estimate of the time left, bounded output."""

import io

from ship_common.progress import duration, Progress, progress_line, STEPS


class Clock:
    """A clock the test moves by hand."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_the_estimate_is_the_mean_time_per_run_times_the_runs_left():
    # 3 of 12 runs in 30 s: 10 s a run, 9 runs left -> 90 s.
    assert progress_line('campaign', 3, 12, 30.0) == \
        'campaign: 3/12 runs, 30 s, about 1 min 30 s left'
    assert progress_line('campaign', 0, 12, 5.0) == 'campaign: 0/12 runs, 5 s'
    assert progress_line('compare_laws', 2, 2, 61.0, what='a / b') == \
        'compare_laws: 2/2 runs, 1 min 01 s, done: a / b'
    assert duration(3725.0) == '1 h 02 min'


def test_every_run_is_a_line_and_quiet_writes_nothing():
    clock, out = Clock(), io.StringIO()
    p = Progress('t', 4, stream=out, clock=clock)
    for i in range(4):
        clock.now += 2.0
        p.advance(what='run %d' % i)
    p.close()
    assert out.getvalue().splitlines() == [
        't: 1/4 runs, 2 s, about 6 s left: run 0', 't: 2/4 runs, 4 s, about 4 s left: run 1',
        't: 3/4 runs, 6 s, about 2 s left: run 2', 't: 4/4 runs, 8 s, done: run 3']
    quiet = io.StringIO()
    q = Progress('t', 4, enabled=False, stream=quiet, clock=clock)
    q.update(4)
    assert quiet.getvalue() == ''


def test_many_runs_give_a_bounded_number_of_lines_and_the_last_one():
    out = io.StringIO()
    p = Progress('t', 10_000, stream=out, clock=Clock())
    for i in range(1, 10_001):
        p.update(i)
    p.update(10_000)        # told twice: written once
    lines = out.getvalue().splitlines()
    assert len(lines) == STEPS and p.lines == STEPS
    assert lines[0].startswith('t: 100/10000 runs') and lines[-1].startswith('t: 10000/10000')
