"""run_mission says "bag written" only for a finished bag (issue 15: a full disk)."""

import yaml

from ship_bringup.run_mission import bag_problem


def _bag(tmp_path, custom):
    (tmp_path / 'metadata.yaml').write_text(yaml.safe_dump(
        {'rosbag2_bagfile_information': {'custom_data': custom}}))
    return str(tmp_path)


def test_a_finished_bag_has_no_problem(tmp_path):
    assert bag_problem(_bag(tmp_path, {'closed_cleanly': 'true'})) is None


def test_a_write_error_is_the_problem(tmp_path):
    got = bag_problem(_bag(tmp_path, {'closed_cleanly': 'false',
                                      'write_error': '[Errno 28] No space left on device'}))
    assert got == 'write error: [Errno 28] No space left on device'


def test_a_bag_not_closed_or_without_metadata(tmp_path):
    assert 'closed_cleanly: false' in bag_problem(_bag(tmp_path, {'closed_cleanly': 'false'}))
    assert 'no readable metadata.yaml' in bag_problem(str(tmp_path / 'none'))


class _Monitor:
    """The supervisor's monitor as drain_recorder sees it: the recorder catches up per spin."""

    def __init__(self, sim_time, recorded):
        self.sim_time = sim_time
        self.recorder_complete = -1.0
        self.recorded = list(recorded)

    def spin(self, timeout):
        if self.recorded:
            self.recorder_complete = self.recorded.pop(0)


class _Child:
    def __init__(self, name, alive=True):
        self.name = name
        self.proc = self
        self.alive = alive

    def poll(self):
        return None if self.alive else 0


def test_the_drain_waits_for_the_recorder_to_reach_the_last_state():
    import time

    from ship_bringup.run_mission import drain_recorder
    mon = _Monitor(156.4, [10.0, 100.0, 156.3, 156.4])
    assert drain_recorder(mon, time.monotonic() + 600.0, [_Child('bag_recorder')])
    assert mon.recorder_complete == 156.4
    # A recorder that never gets there: the deadline ends the wait (the bag says the rest).
    assert not drain_recorder(_Monitor(156.4, [10.0]), time.monotonic() + 0.2,
                              [_Child('bag_recorder')])
    # A dead recorder (or none): nothing to wait for.
    assert not drain_recorder(_Monitor(156.4, []), time.monotonic() + 600.0,
                              [_Child('bag_recorder', alive=False)])
    assert not drain_recorder(_Monitor(156.4, []), time.monotonic() + 600.0, [])
