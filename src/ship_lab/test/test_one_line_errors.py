"""Bad input to the lab tools: one line on stderr and exit 2, never a traceback."""

import glob
import os

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

from ship_bags import play_bag
from ship_bags.bag_writer import BagWriter, qos_dict
from ship_ros.ros_conversions import fill_odometry
from ship_lab import analyze_bag, campaign, compare_laws, convergence


def _write(folder, steps):
    """Write ``steps`` states at 10 Hz (odometry and a rudder command), zstd chunks."""
    w = BagWriter(folder, {}, {'scenario_name': 'synthetic'})
    q = [qos_dict('reliable', 'volatile', 10)]
    w.add_topic('/odom', 'nav_msgs/msg/Odometry', q)
    w.add_topic('/rudder_cmd', 'std_msgs/msg/Float64', q)
    for k in range(steps):
        ns = k * 100_000_000
        w.write('/odom', ns, serialize_message(fill_odometry(Odometry(), ns, 0.1 * k, 2.0, 0.0,
                                                             1.0, 0.0, 0.0)))
        w.write('/rudder_cmd', ns, serialize_message(Float64(data=0.1)))
    w.close()


def _one_line(capsys, prog):
    err = capsys.readouterr().err.strip()
    assert 'Traceback' not in err
    assert len(err.splitlines()) == 1, err
    assert err.startswith(prog + ': '), err
    return err


def test_analyze_bag_corrupt_chunk_is_one_line(tmp_path, capsys):
    """Bytes flipped inside a compressed chunk (zstd) are refused with the reason, exit 2."""
    folder = str(tmp_path / 'bag')
    _write(folder, 600)
    mcap = glob.glob(os.path.join(folder, '*.mcap'))[0]
    data = bytearray(open(mcap, 'rb').read())
    for i in range(len(data) // 3, len(data) // 3 + 64):
        data[i] ^= 0xff
    with open(mcap, 'wb') as f:
        f.write(data)
    assert analyze_bag.main([folder]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert 'Traceback' not in '\n'.join(err)
    assert err[-1].startswith('analyze_bag: ') and 'corrupt' in err[-1], err


@pytest.mark.parametrize('rate', ['1e-300', '1e-4', '-1', 'nan', 'inf', '1e300'])
def test_play_bag_rate_out_of_range_is_one_line(tmp_path, capsys, rate):
    """A rate outside {0} and [MIN_RATE, MAX_RATE] is refused before any sleep."""
    folder = str(tmp_path / 'bag')
    _write(folder, 5)
    assert play_bag.main([folder, '--rate', rate]) == 2
    assert '--rate' in _one_line(capsys, 'play_bag')


def test_compare_laws_set_value_not_yaml_is_one_line(capsys):
    """--set 'vf_guidance.delta=[1' (unterminated YAML) names the key and the YAML problem."""
    assert compare_laws.main(['--set', 'vf_guidance.delta=[1']) == 2
    assert 'vf_guidance.delta' in _one_line(capsys, 'compare_laws')


def test_convergence_error_beyond_the_time_limit_range_is_one_line(capsys):
    """--errors 2e5 needs a time limit beyond the mission's range: refused before any run."""
    assert convergence.main(['--errors', '2e5']) == 2
    assert 'time_limit' in _one_line(capsys, 'convergence')


def test_campaign_non_utf8_spec_is_one_line(tmp_path, capsys):
    """A spec file that is not UTF-8 names the byte and its offset."""
    spec = tmp_path / 'bad.yaml'
    spec.write_bytes(b'scenario: short_two_legs\n# \xff\xfe\n')
    assert campaign.main([str(spec)]) == 2
    assert 'not UTF-8' in _one_line(capsys, 'campaign')


@pytest.mark.parametrize('tool', ['analyze_bag', 'play_bag'])
def test_a_flipped_bit_in_the_scenario_record_is_one_line(tmp_path, capsys, tool):
    """One bit flipped inside the stored scenario record: exit 2, one line naming it."""
    folder = str(tmp_path / 'bag')
    w = BagWriter(folder, {}, {'scenario_name': 'synthetic',
                               'scenario_yaml': 'ship_sim:\n  ros__parameters: {}\n'})
    q = [qos_dict('reliable', 'volatile', 10)]
    w.add_topic('/rudder_cmd', 'std_msgs/msg/Float64', q)
    w.write('/rudder_cmd', 0, serialize_message(Float64(data=0.1)))
    w.close()
    mcap = glob.glob(os.path.join(folder, '*.mcap'))[0]
    data = bytearray(open(mcap, 'rb').read())
    at = data.index(b'ros__parameters')      # inside the record's value (stored uncompressed)
    data[at] ^= 0x80                          # 'r' (0x72) -> 0xf2: not UTF-8
    with open(mcap, 'wb') as f:
        f.write(data)
    main = analyze_bag.main if tool == 'analyze_bag' else play_bag.main
    assert main([folder]) == 2
    err = _one_line(capsys, tool)
    assert 'scenario record' in err and 'damaged' in err, err


def test_campaign_spec_with_a_duplicate_key_is_refused(tmp_path, capsys):
    """A key given twice is refused, as in a scenario file (PyYAML kept the last silently)."""
    spec = tmp_path / 'twice.yaml'
    spec.write_text('base: short_two_legs\ntime_limit: 50\ntime_limit: 60\n')
    assert campaign.main([str(spec)]) == 2
    err = _one_line(capsys, 'campaign')
    assert "line 3: key 'time_limit' given twice" in err, err


def test_campaign_spec_reads_exponent_floats_as_numbers():
    """``2e2`` is the number 200.0 in a spec, as in a scenario file (YAML 1.1 left a string)."""
    from ship_common.scenario import read_yaml
    assert read_yaml('time_limit: 2e2\n') == {'time_limit': 200.0}
    _, _, opts = campaign.expand_spec(read_yaml('base: short_two_legs\ntime_limit: 2e2\n'))
    assert opts['time_limit'] == 200.0
