"""
A signal at any point of a recording: the file reads back and the metadata is true.

The signal is raised from inside the writer: at the k-th write to the .mcap file (a chunk, the
summary, the footer), for k over every write of a recording, so that it lands where the main
thread is at that moment, inside the MCAP writer. Small chunks make many of those writes
chunk writes.
"""

import os
import signal
import subprocess
import sys
from collections import Counter

import pytest
import yaml

from lockstep_data import lockstep_publications
from ship_bags import bag_writer
from ship_bags.bag_reader import read_bag, ROSBAGS
from ship_bags.bag_recorder import TOPICS
from ship_bags.bag_writer import BagWriter
from ship_bags.recording import name_missing_tail, Recording
from ship_common import interrupts
from ship_common.registry import answer_topics, step_topics

N_STATES = 120
CHUNK = 600          # bytes: a chunk every few states
TYPES = {t: ty for t, (ty, _latched) in TOPICS.items()}


def _messages():
    """(topic, src, seq, data) of a lockstep recording, as the recorder receives them."""
    out = []
    for topic, src, stamp, seq, label in lockstep_publications(N_STATES):
        if topic in ('/odom', '/ground_truth'):
            data = _stamped(stamp, 48)
        elif topic == '/clock':
            data = _stamped(stamp, 0)
        elif topic in ('/path_reference', '/current_estimate'):
            data = _stamped(stamp, 32)
        else:
            data = b'\x00\x01\x00\x00' + label.ljust(8, b'.')[:8]
        out.append((topic, src, seq, data))
    return out


def _stamped(stamp, extra):
    sec, nsec = divmod(stamp, 1_000_000_000)
    return (b'\x00\x01\x00\x00' + sec.to_bytes(4, 'little') + nsec.to_bytes(4, 'little')
            + bytes(extra))


class _SignalAt:
    """Wrap the writer's .mcap file: raise ``sig`` inside the ``k``-th write call."""

    def __init__(self, monkeypatch, k, sig=signal.SIGINT):
        self.k, self.n, self.sig = k, 0, sig
        real_open = open

        def fake_open(path, mode='r', *args, **kw):
            f = real_open(path, mode, *args, **kw)
            if str(path).endswith('.mcap') and 'w' in mode:
                return _Wrapped(f, self)
            return f
        monkeypatch.setattr(bag_writer, 'open', fake_open, raising=False)


class _Wrapped:
    def __init__(self, f, at):
        self.f, self.at = f, at

    def write(self, data):
        self.at.n += 1
        if self.at.n == self.at.k:
            half = len(data) // 2
            self.f.write(data[:half])
            signal.raise_signal(self.at.sig)     # its handler runs here, mid-write
            return half + self.f.write(data[half:])
        return self.f.write(data)

    def __getattr__(self, name):
        return getattr(self.f, name)


def _custom(folder):
    with open(os.path.join(folder, 'metadata.yaml')) as f:
        info = yaml.safe_load(f)['rosbag2_bagfile_information']
    return info, info['custom_data']


def _file_writes(tmp_path, monkeypatch):
    """Count the .mcap writes of a whole recording (no signal)."""
    at = _SignalAt(monkeypatch, k=-1)
    rec = Recording(BagWriter(str(tmp_path / 'count'), chunk_size=CHUNK), TYPES, True)
    for topic, src, seq, data in _messages():
        rec.on_message(topic, data, src, seq)
    rec.place_held()
    rec.close()
    return at.n


def _check_bag(folder, fed):
    """The bag reads with rosbags, its metadata holds the file's counts, and says the truth."""
    bag = read_bag(folder)
    assert bag.reader == ROSBAGS and bag.complete, bag.problem
    info, custom = _custom(folder)
    in_file = Counter(topic for topic, _t, _d in bag.messages)
    assert {t['topic_metadata']['name']: t['message_count']
            for t in info['topics_with_message_count']} == dict(in_file)
    assert info['message_count'] == len(bag.messages)
    assert custom['closed_cleanly'] == 'true'
    # Every message taken before the stop is in the file (the message in hand finished).
    assert Counter((t, d) for t, _log, d in bag.messages) == Counter(
        (t, d) for t, _s, _q, d in fed)
    # placement: exact only for a bag whose every state has every answer.
    states = sorted(log for log, _d in bag.of('/odom'))
    whole = all(Counter(log for log, _d in bag.of(t)) == Counter(
        states if t not in step_topics() else states[:-1])
        for t in (*answer_topics(), *step_topics()))
    assert (custom['placement'] == 'exact') == whole, custom.get('placement_report')
    return custom['placement']


def test_a_signal_inside_any_write_never_cuts_the_recording(tmp_path, monkeypatch):
    total = _file_writes(tmp_path, monkeypatch)
    assert total > 60          # chunks, then the summary and the footer
    msgs = _messages()
    verdicts = Counter()
    step = max(1, total // 40)
    for k in sorted(set(range(1, total + 1, step)) | set(range(total - 3, total + 1))):
        at = _SignalAt(monkeypatch, k)
        folder = str(tmp_path / ('k%d' % k))
        previous = interrupts.install(raising=False)      # the recorder's handler
        try:
            rec = Recording(BagWriter(folder, chunk_size=CHUNK), TYPES, True)
            fed = []
            for m in msgs:          # the recorder's loop: a signal is looked at between
                if interrupts.signal_seen() is not None:
                    break
                fed.append(m)
                topic, src, seq, data = m
                rec.on_message(topic, data, src, seq)
            rec.place_held()
            rec.close()
        finally:
            interrupts.restore(previous)
        assert at.n >= k
        verdicts[_check_bag(folder, fed)] += 1
    assert verdicts['inexact'] > 0 and verdicts['exact'] > 0, verdicts


def test_a_raised_interrupt_comes_between_two_messages(tmp_path, monkeypatch):
    """A tool with the raising handler: KeyboardInterrupt after a write, never inside one."""
    msgs = _messages()
    for k in (5, 17, 40, 77):
        _SignalAt(monkeypatch, k)
        folder = str(tmp_path / ('k%d' % k))
        previous = interrupts.install()
        try:
            w = BagWriter(folder, chunk_size=CHUNK)
            done = []
            with pytest.raises(KeyboardInterrupt):
                for topic, _src, _seq, data in msgs:
                    if topic not in w.topics:
                        w.add_topic(topic, TYPES[topic], [])
                    w.write(topic, len(done), data)
                    done.append(topic)
            # Raised as the write in hand returned (that message counts), or after add_topic.
            assert sum(w.written().values()) - len(done) in (0, 1)
            w.close()
        finally:
            interrupts.restore(previous)
        bag = read_bag(folder)
        assert bag.reader == ROSBAGS and bag.complete
        assert Counter(t for t, _l, _d in bag.messages) == Counter(w.written())
        assert _custom(folder)[1]['closed_cleanly'] == 'true'


def test_a_file_that_does_not_hold_what_was_written_is_not_clean(tmp_path, monkeypatch):
    folder = str(tmp_path / 'short')
    rec = Recording(BagWriter(folder, chunk_size=CHUNK), TYPES, True)
    for topic, src, seq, data in _messages():
        rec.on_message(topic, data, src, seq)
    rec.place_held()
    real = bag_writer.read_back

    def one_less(path):
        got = real(path)
        got.counts['/rudder_cmd'] -= 1
        return got
    monkeypatch.setattr(bag_writer, 'read_back', one_less)
    assert 'handed to the writer' in rec.close()
    _info, custom = _custom(folder)
    assert custom['closed_cleanly'] == 'false' and custom['placement'] == 'inexact'
    assert 'the file holds' in custom['readback_error']
    assert '"unwritten": {"/rudder_cmd": {"handed": %d, "in_file": %d}}' % (
        N_STATES, N_STATES - 1) in custom['placement_report']


def test_the_tail_the_sim_produced_is_named_in_the_bag(tmp_path):
    folder = str(tmp_path / 'tail')
    rec = Recording(BagWriter(folder, chunk_size=CHUNK), TYPES, True)
    for topic, src, seq, data in _messages():
        rec.on_message(topic, data, src, seq)
    rec.place_held()
    rec.close()
    _info, custom = _custom(folder)
    assert custom['last_state_ns'] == str((N_STATES - 1) * 100_000_000)
    assert custom['placement'] == 'exact'
    # The sim went on to state N_STATES + 29: 30 states after the last one recorded.
    assert name_missing_tail(folder, (N_STATES - 1) * 100_000_000, 100_000_000) is None
    tail = name_missing_tail(folder, (N_STATES + 29) * 100_000_000, 100_000_000)
    assert tail == {'count': 30, 'first_ns': N_STATES * 100_000_000,
                    'last_ns': (N_STATES + 29) * 100_000_000}
    _info, custom = _custom(folder)
    assert custom['placement'] == 'inexact'
    assert '"missing_tail": {"count": 30' in custom['placement_report']
    assert read_bag(folder).complete


def test_sigint_to_the_recorder_process_closes_a_true_bag(tmp_path):
    folder = str(tmp_path / 'proc')
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.Popen([sys.executable, '-m', 'ship_bags.bag_recorder', '--output', folder],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # Up: it says so once its subscriptions exist (its first log line).
        lines = []
        while not lines or 'recording' not in lines[-1]:
            lines.append(proc.stdout.readline())
            assert lines[-1], ''.join(lines)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, out
    assert 'Traceback' not in out, out
    _info, custom = _custom(folder)
    assert custom['closed_cleanly'] == 'true'
    assert read_bag(folder).complete
