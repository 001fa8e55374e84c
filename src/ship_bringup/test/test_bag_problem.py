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
