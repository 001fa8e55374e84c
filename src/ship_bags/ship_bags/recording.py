"""
The bag recorder's core (pure, no rclpy): arrivals in, placed messages to the bag, a true close.

:class:`Recording` takes each arrival (topic, serialized bytes, publisher source timestamp,
sequence number), passes it through :class:`ship_bags.placement.FirstState` and
:class:`ship_bags.placement.StepPlacer`, and writes what they place through
:class:`ship_bags.bag_writer.BagWriter`. Every message handed to the writer is counted in
``handed`` before its write and in ``written`` after it returns.

:meth:`Recording.close` places what is still held, finishes the MCAP file and reads it back
(:meth:`BagWriter.finish`), then writes the final metadata: ``placement: exact`` only when the
placer found every state with every answer, nothing lost, **and** the file holds, per topic,
every message handed to the writer. Otherwise ``placement: inexact`` and a
``placement_report`` (JSON) that also says ``unwritten`` (``{topic: {'handed': n, 'in_file':
m}}``) when the file lacks messages. ``last_state_ns`` in custom_data is the stamp of the
last state (/odom) the file holds, read back from it: a supervisor that knows the last state
the sim produced names the states the bag lacks after it (:func:`name_missing_tail`, through
:func:`ship_bags.placement.tail_missing`).
"""

import json
import os
from typing import Callable

from ship_bags.bag_writer import amend_custom_data, BagWriter
from ship_bags.cdr import decode_stamp_ns
from ship_bags.placement import CLOCK, FirstState, STAMPED, STATE, StepPlacer, tail_missing
from ship_common.registry import answer_topics, repeated_topics, step_topics

#: custom_data key: stamp [ns] of the last /odom the bag file holds (read back from it).
LAST_STATE = 'last_state_ns'
#: placement_report key: the states at the end of the mission that the bag lacks.
MISSING_TAIL = 'missing_tail'


class Recording:
    """Placement and writing of one recording; ``close()`` writes metadata the file proves."""

    def __init__(self, writer: BagWriter, topics: dict[str, str], lockstep: bool = False,
                 qos_of: Callable[[str], list] = lambda topic: []) -> None:
        self.writer = writer
        self.topics = topics            #: topic -> type name
        self.qos_of = qos_of            #: offered QoS of a topic (asked at its first message)
        self.placer = (StepPlacer(answers=answer_topics(), after_step=step_topics())
                       if lockstep else StepPlacer())
        self.first = FirstState(repeated_topics())
        self.latest_src: dict[str, int] = {}     #: source time of each topic's latest placed
        self.state_src: tuple[int, int] | None = None   #: (src, stamp) of the latest state
        self.handed = {t: 0 for t in topics}     #: placed and handed to the writer
        self.written = {t: 0 for t in topics}    #: their writes returned
        self._qos_seen: dict[str, list] = {}
        self.closed = False

    def on_message(self, topic: str, data: bytes, src: int, seq: int) -> None:
        """
        Take one arrival; write what can be placed now.

        ``src``: the publisher's source timestamp [ns]; ``seq``: its publication sequence
        number (0 where it does not count: a topic with several publishers).
        """
        if topic not in self._qos_seen:
            self._qos_seen[topic] = self.qos_of(topic)
        stamp = decode_stamp_ns(data) if topic in (STATE, CLOCK, *STAMPED) else None
        self._place(self.first.on_message(topic, src, data, stamp, seq))

    def _place(self, actions: list) -> None:
        """Carry out FirstState's actions: place a message or only take its number."""
        for place, (topic, src, data, stamp, seq) in actions:
            if not place:
                self.placer.note_sequence(topic, seq)
                continue
            for t, log_time, raw in self.placer.on_message(topic, src, data, stamp, seq):
                self._write(t, log_time, raw)
            self.latest_src[topic] = max(src, self.latest_src.get(topic, src))
            if topic == STATE:
                self.state_src = (src, stamp)

    def _write(self, topic: str, log_time: int, data: bytes) -> None:
        """Hand one placed message to the writer (BagError on a write error)."""
        self.handed[topic] += 1
        if topic not in self.writer.topics:
            self.writer.add_topic(topic, self.topics[topic], self._qos_seen.get(topic, []))
        self.writer.write(topic, log_time, data)
        self.written[topic] += 1

    def place_held(self) -> None:
        """Place and write everything still held (the end of the recording)."""
        self._place(self.first.give_up())
        for t, log_time, raw in self.placer.finish():
            self._write(t, log_time, raw)

    def unwritten(self) -> dict[str, dict[str, int]]:
        """Return {topic: {'handed', 'in_file'}} where the finished file lacks messages."""
        in_file = self.writer.file.counts if self.writer.file is not None else {}
        return {t: {'handed': n, 'in_file': in_file.get(t, 0)}
                for t, n in self.handed.items() if in_file.get(t, 0) != n}

    def close(self) -> str:
        """
        Finish the bag with metadata the file proves; return the placement summary ('' exact).

        Call :meth:`place_held` first (the recorder does, after its drain); a write error
        before (the writer refuses) leaves ``closed_cleanly: 'false'`` with ``write_error``.
        """
        if self.closed:
            return ''
        self.closed = True
        w = self.writer
        file = w.finish()
        unwritten = self.unwritten()
        exact = self.placer.exact() and w.proven() and not unwritten
        w.custom_data['placement'] = 'exact' if exact else 'inexact'
        if file is not None and file.last_ns.get(STATE) is not None:
            w.custom_data[LAST_STATE] = str(file.last_ns[STATE])
        summary = ''
        if not exact:
            rep = self.placer.report()
            rep['recovered_from_clock'] = len(rep.pop('recovered_from_clock_ns'))
            if unwritten:
                rep['unwritten'] = unwritten
            w.custom_data['placement_report'] = json.dumps(rep, sort_keys=True)
            summary = placement_summary(rep) or 'the bag file does not prove the recording'
        w.close()
        return summary


def placement_summary(rep: dict) -> str:
    """Return one line on what a placement report says was lost or is not placed for sure."""
    parts = []
    if rep.get('lost'):
        lost = sorted(rep['lost'].items())
        parts.append('lost by DDS: %s' % ', '.join('%s %d' % kv for kv in lost))
    recovered = rep.get('recovered_from_clock', 0)
    if recovered:
        parts.append('%d states placed from /clock (their /odom lost)' % recovered)
    for kind, what in (('missing', 'states without'), ('extra', 'states with two of')):
        for topic, m in sorted(rep.get(kind, {}).items()):
            parts.append('%d %s %s between t = %.1f and %.1f s' % (
                m['count'], what, topic, m['first_ns'] * 1e-9, m['last_ns'] * 1e-9))
    if rep.get('holes_ns'):
        parts.append('%d messages not placed for sure between %s' % (
            sum(rep['uncertain'].values()), ', '.join(
                't = %.1f-%.1f s' % (a * 1e-9, b * 1e-9) for a, b in rep['holes_ns'])))
    for topic, n in sorted(rep.get('unwritten', {}).items()):
        parts.append('%s: %d handed to the writer, %d in the file' % (
            topic, n['handed'], n['in_file']))
    tail = rep.get(MISSING_TAIL)
    if tail:
        parts.append('the last %d states (t = %.1f-%.1f s) are not in the bag' % (
            tail['count'], tail['first_ns'] * 1e-9, tail['last_ns'] * 1e-9))
    return '; '.join(parts)


def name_missing_tail(folder: str, last_produced_ns: int, period_ns: int) -> dict | None:
    """
    Name in a closed bag the states the sim produced after the last one the bag holds.

    ``last_produced_ns``: the stamp of the last state the sim produced (a supervisor knows
    it: the sim's halt status); ``period_ns``: its step. Reads ``last_state_ns`` from the
    bag's custom_data; when states are lacking, sets ``placement: inexact`` and adds
    :data:`MISSING_TAIL` (``{'count', 'first_ns', 'last_ns'}``) to ``placement_report``, and
    returns it; None when the bag lacks none.
    """
    import yaml
    with open(os.path.join(folder, 'metadata.yaml'), encoding='utf-8') as f:
        info = (yaml.safe_load(f) or {}).get('rosbag2_bagfile_information') or {}
    custom = info.get('custom_data') or {}
    last = custom.get(LAST_STATE)
    tail = tail_missing(int(last) if last is not None else None, last_produced_ns, period_ns)
    if tail is None:
        return None
    rep = json.loads(custom.get('placement_report') or '{}')
    rep[MISSING_TAIL] = tail
    amend_custom_data(folder, {'placement': 'inexact',
                               'placement_report': json.dumps(rep, sort_keys=True)})
    return tail
