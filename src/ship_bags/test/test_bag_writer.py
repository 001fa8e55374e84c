"""Bag writer and reader: round trip, rosbag2's definition text, truncation, errors."""

import os

import pytest
import yaml
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

from ship_bags.bag_format import BagError, MCAP_MAGIC
from ship_bags.bag_reader import FALLBACK, read_bag, ROSBAGS
from ship_bags.bag_writer import BagWriter, qos_dict
from ship_bags.msg_schema import _interface_file, message_definition, type_hash
from ship_ros.ros_conversions import fill_odometry


def _odom(k):
    msg = fill_odometry(Odometry(), k * 100_000_000, 1.0 + k, -2.5 * k, 0.3 * k, 0.41, -0.02,
                        0.01 * k, frame_id='map', child_frame_id='base_link_%d' % (k % 3))
    return msg


def _write(folder, n=500):
    w = BagWriter(str(folder), {'scenario_name': 'test'}, {'scenario_yaml': 'a: 1'},
                  chunk_size=4096)
    w.add_topic('/odom', 'nav_msgs/msg/Odometry', [qos_dict('reliable', 'volatile', 10)])
    w.add_topic('/x', 'std_msgs/msg/Float64', [qos_dict('reliable', 'transient_local', 1)])
    sent = []
    for k in range(n):
        a = serialize_message(_odom(k))
        b = serialize_message(Float64(data=k * 0.5))
        w.write('/odom', k * 100_000_000, a)
        w.write('/x', k * 100_000_000, b)
        sent += [('/odom', k * 100_000_000, a), ('/x', k * 100_000_000, b)]
    w.close()
    return sent


def _msg_text(type_name):
    with open(_interface_file(type_name, '.msg'), encoding='utf-8') as f:
        return f.read()


def test_definition_text_is_rosbag2s():
    # rosbag2_cpp's LocalMessageDefinitionSource: the root text as shipped, then depth first,
    # in sorted order of the names as the fields spell them, each once: '\n', 80 '=', '\n',
    # 'MSG: pkg/Type\n' and the text. PoseStamped spells 'std_msgs/Header' and 'Pose';
    # Pose spells 'Point' and 'Quaternion'; Header spells 'builtin_interfaces/Time'.
    def sec(name):
        pkg, typ = name.split('/')
        return '\n' + '=' * 80 + '\nMSG: ' + name + '\n' + _msg_text('%s/msg/%s' % (pkg, typ))
    want = (_msg_text('geometry_msgs/msg/PoseStamped') + sec('geometry_msgs/Pose')
            + sec('geometry_msgs/Point') + sec('geometry_msgs/Quaternion')
            + sec('std_msgs/Header') + sec('builtin_interfaces/Time'))
    assert message_definition('geometry_msgs/msg/PoseStamped') == want
    assert message_definition('std_msgs/msg/Float64') == _msg_text('std_msgs/msg/Float64')
    odom = message_definition('nav_msgs/msg/Odometry')
    assert odom.count('MSG: ') == 9 and 'MSG: std_msgs/msg/' not in odom


def test_round_trip_through_rosbags(tmp_path):
    sent = _write(tmp_path / 'b')
    bag = read_bag(str(tmp_path / 'b'))
    assert bag.complete and bag.reader == ROSBAGS and bag.storage == 'mcap'
    assert bag.messages == sent
    assert bag.scenario == {'scenario_yaml': 'a: 1'}
    assert bag.topics == {'/odom': 'nav_msgs/msg/Odometry', '/x': 'std_msgs/msg/Float64'}
    assert bag.latched == {'/x'}
    # rosbags checked every stored RIHS01 hash against the stored definitions; the
    # typestore built from them decodes what rclpy serialized.
    _, m = list(bag.decode('/odom'))[7]
    ref = _odom(7)
    assert m.child_frame_id == ref.child_frame_id
    assert m.pose.pose.orientation.z == ref.pose.pose.orientation.z
    assert m.twist.twist.angular.z == ref.twist.twist.angular.z
    assert [v.data for _, v in bag.decode('/x')][:3] == [0.0, 0.5, 1.0]
    info = yaml.safe_load(open(tmp_path / 'b' / 'metadata.yaml'))['rosbag2_bagfile_information']
    assert info['message_count'] == 1000
    assert info['duration']['nanoseconds'] == 499 * 100_000_000
    assert info['custom_data'] == {'scenario_name': 'test', 'closed_cleanly': 'true'}
    assert info['topics_with_message_count'][0]['topic_metadata'][
        'type_description_hash'] == type_hash('nav_msgs/msg/Odometry')


def test_writer_refuses_an_existing_folder(tmp_path):
    (tmp_path / 'b').mkdir()
    with pytest.raises(BagError, match='exists already'):
        BagWriter(str(tmp_path / 'b'))


@pytest.mark.parametrize('fraction', [0.05, 0.3, 0.5, 0.77, 0.99])
def test_a_cut_bag_reads_up_to_its_last_complete_chunk(tmp_path, fraction):
    sent = _write(tmp_path / 'b')
    path = tmp_path / 'b' / 'b_0.mcap'
    data = path.read_bytes()
    path.write_bytes(data[:int(len(data) * fraction)])
    bag = read_bag(str(tmp_path / 'b'))
    assert not bag.complete and bag.problem and bag.reader == FALLBACK
    assert bag.messages == sent[:len(bag.messages)]
    if fraction > 0.3:
        assert len(bag.messages) > 0.5 * fraction * len(sent)
        assert [v.data for _, v in bag.decode('/x')][1] == 0.5


def test_not_mcap_and_missing(tmp_path):
    with pytest.raises(BagError, match='no such bag'):
        read_bag(str(tmp_path / 'nope'))
    junk = tmp_path / 'j.mcap'
    junk.write_bytes(b'hello')
    with pytest.raises(BagError, match='not an MCAP file'):
        read_bag(str(junk))
    magic = tmp_path / 'm.mcap'
    magic.write_bytes(MCAP_MAGIC)
    with pytest.raises(BagError, match='no MCAP header record'):
        read_bag(str(magic))
    os.mkdir(tmp_path / 'd')
    (tmp_path / 'd' / 'metadata.yaml').write_text(
        'rosbag2_bagfile_information: {storage_identifier: rosbag_v2}\n')
    with pytest.raises(BagError, match="storage 'rosbag_v2' is not supported"):
        read_bag(str(tmp_path / 'd'))


def test_a_full_disk_stops_the_writer_and_leaves_a_readable_bag(tmp_path, full_disk):
    full_disk(60_000)
    w = BagWriter(str(tmp_path / 'b'), chunk_size=4096)
    w.add_topic('/odom', 'nav_msgs/msg/Odometry', [qos_dict('reliable', 'volatile', 10)])
    sent = 0
    with pytest.raises(BagError, match='No space left on device'):
        for k in range(5000):
            w.write('/odom', k * 100_000_000, serialize_message(_odom(k)))
            sent += 1
    with pytest.raises(BagError, match='writing stopped after an error'):
        w.write('/odom', 0, serialize_message(_odom(0)))
    w.close()
    bag = read_bag(str(tmp_path / 'b'))
    assert not bag.complete and bag.reader == FALLBACK
    assert 100 < bag.count('/odom') <= sent
    info = yaml.safe_load(open(tmp_path / 'b' / 'metadata.yaml'))['rosbag2_bagfile_information']
    assert info['custom_data']['closed_cleanly'] == 'false'
    assert 'No space left' in info['custom_data']['write_error']


def test_a_disk_full_for_every_new_file_still_gets_write_error_and_no_tmp(tmp_path, monkeypatch,
                                                                          full_disk):
    # A real full disk refuses the .mcap's next chunk and every new file (metadata.yaml.tmp
    # too); the metadata goes over the bytes the first metadata.yaml reserved.
    import errno

    from ship_bags import bag_writer

    full_disk(30_000)
    mcap_open = bag_writer.open
    full = {'on': False}

    class NoRoom:
        def __init__(self, path):
            self.f = mcap_open(path, 'w')

        def write(self, data):
            raise OSError(errno.ENOSPC, 'No space left on device')

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

    def fake_open(path, mode='r', *args, **kw):
        if full['on'] and 'w' in mode and not str(path).endswith('.mcap'):
            return NoRoom(path)
        return mcap_open(path, mode, *args, **kw)
    monkeypatch.setattr(bag_writer, 'open', fake_open, raising=False)
    w = BagWriter(str(tmp_path / 'b'), chunk_size=4096)
    w.add_topic('/odom', 'nav_msgs/msg/Odometry', [qos_dict('reliable', 'volatile', 10)])
    with pytest.raises(BagError, match='No space left on device'):
        for k in range(5000):
            w.write('/odom', k * 100_000_000, serialize_message(_odom(k)))
    full['on'] = True
    w.close()
    assert sorted(os.listdir(tmp_path / 'b')) == ['b_0.mcap', 'metadata.yaml']
    info = yaml.safe_load(open(tmp_path / 'b' / 'metadata.yaml'))['rosbag2_bagfile_information']
    assert info['custom_data']['closed_cleanly'] == 'false'
    assert 'No space left' in info['custom_data']['write_error']
    assert info['topics_with_message_count'][0]['message_count'] > 50
