"""
Which sim step a recorded message belongs to, from publisher source timestamps (pure).

The recorder logs /odom and /clock at their stamps. A Float64 has no stamp: it is logged at the
stamp of the latest state (/odom) the sim had published before it was sent (source timestamps
of one host's clock), so a command is logged at the step it answers, whatever order the
recorder's executor hands the topics over in. A message with a header stamp equal to the state
it answers (/path_reference) is logged at that stamp.

A lagging recorder (paused, starved of CPU) receives bursts, and DDS may drop what its
publishers' history no longer holds. Then:

* a message waits until every state sent before it has arrived: both /odom and /clock have
  passed its source timestamp (each topic arrives in order);
* a state whose /odom was lost but whose /clock arrived is placed from the /clock (listed in
  ``recovered``);
* a state lost on both topics (a gap in the publishers' sequence numbers that no /clock fills)
  leaves a hole: messages sent in it cannot be placed for sure. They are logged at the state
  before the hole and counted in ``uncertain``; the hole's stamps go to ``holes_ns``;
* messages lost on a topic with one publisher are counted in ``lost`` (sequence-number gaps;
  the numbers count per publisher, so the caller passes 0 for topics with several). The first
  sequence number counts too: a writer's numbers start at 1, so a first message numbered 14
  says 13 were lost before it (a reader matched late);
* with ``answers`` (lockstep: every state is answered once on each of these topics) and
  ``after_step`` (published by the step from a state to the next: every state but the last),
  a state without its answer, or with two, is named in ``missing`` / ``extra`` with the
  topic, the count and the time range.

:meth:`StepPlacer.report` says all of it; the recorder stores it in the bag.

Memory is bounded: a state's answer counts are judged (missing, extra) and dropped once each
topic has placed a message at a later state (a topic's messages are placed in order), every
:data:`SETTLE_EVERY` states; the timeline keeps two machine integers per state, and the
/odom stamps a late /clock is checked against are the latest :data:`KEEP_STAMPS` (an older
/clock is not taken as a state). :func:`tail_missing` names the states at the end that a
recording lacks, from the last state the sim produced.
:class:`FirstState` is the recorder's start: when the sim republishes its initial state (its
watchdog does while no command came), one copy of that state goes to the placer and the
repeats are dropped.
"""

import bisect
from array import array
from collections import Counter
from dataclasses import dataclass, field

STATE = '/odom'
CLOCK = '/clock'
#: Topics whose header stamp is the stamp of the state they answer.
STAMPED = ('/path_reference', '/ground_truth')
#: States between two judgments of the answer counts (StepPlacer's memory bound).
SETTLE_EVERY = 1000
#: /odom stamps kept for the check of a late /clock (states).
KEEP_STAMPS = 20000


def tail_missing(last_recorded_ns: int | None, last_produced_ns: int,
                 period_ns: int) -> dict | None:
    """
    Return the states after the last recorded one up to the last produced, or None.

    ``{'count': n, 'first_ns': a, 'last_ns': b}``: the states the sim produced at
    ``period_ns`` steps after ``last_recorded_ns`` (None: no state recorded, from t = 0)
    through ``last_produced_ns``, which the recording lacks.
    """
    first = 0 if last_recorded_ns is None else last_recorded_ns + period_ns
    if period_ns <= 0 or last_produced_ns < first - period_ns // 2:
        return None
    count = int(round((last_produced_ns - first) / period_ns)) + 1
    if count <= 0:
        return None
    return {'count': count, 'first_ns': first, 'last_ns': first + (count - 1) * period_ns}


def _ints() -> array:
    return array('q')


@dataclass
class _Hole:
    """States lost on /odom between two that arrived, not (yet) all recovered from /clock."""

    src_a: int
    src_b: int
    stamp_a: int
    stamp_b: int
    missing: int      #: states still unknown


@dataclass
class StepPlacer:
    """Source-timestamp placement of per-step messages; feed arrivals, write what it returns."""

    src: array = field(default_factory=_ints)      #: states' source timestamps, sorted
    stamp: array = field(default_factory=_ints)    #: their stamps [ns]
    odom_stamps: set[int] = field(default_factory=set)   #: the latest KEEP_STAMPS
    odom_kept_from: int | None = None      #: stamps before this one were dropped [ns]
    clocks: dict[int, int] = field(default_factory=dict)   #: stamp -> src, /odom not seen
    frontier: dict[str, int] = field(default_factory=dict)  #: last src of /odom and /clock
    last_seq: dict[str, int] = field(default_factory=dict)
    pending: list[tuple[int, str, bytes]] = field(default_factory=list)
    holes: list[_Hole] = field(default_factory=list)
    lost: Counter = field(default_factory=Counter)
    uncertain: Counter = field(default_factory=Counter)
    recovered: list[int] = field(default_factory=list)
    last_odom: tuple[int, int] | None = None          #: (src, stamp) of the latest /odom
    answers: tuple[str, ...] = ()      #: topics that answer every state once (lockstep)
    after_step: tuple[str, ...] = ()   #: topics answered by every state but the last
    placed: dict[str, Counter] = field(default_factory=dict)  #: topic -> {stamp: count}
    lost_first: Counter = field(default_factory=Counter)  #: lost before a topic's first
    last_placed: dict[str, int] = field(default_factory=dict)   #: topic -> latest stamp
    judged_idx: dict[str, int] = field(default_factory=dict)    #: topic -> timeline index
    judged: dict[str, dict] = field(default_factory=dict)   #: (kind, topic) -> its states

    def on_message(self, topic: str, src: int, data: bytes, stamp: int | None = None,
                   seq: int = 0) -> list[tuple[str, int, bytes]]:
        """
        Take one arrival; return the (topic, log time [ns], data) that can be written now.

        ``src``: the publisher's source timestamp [ns]; ``stamp``: the header stamp (/odom,
        /clock and :data:`STAMPED`); ``seq``: the publication sequence number (0: unknown).
        """
        gap = self._sequence(topic, seq)
        if topic == STATE:
            return self._count([(topic, stamp, data)] + self._on_state(src, stamp, gap))
        if topic == CLOCK:
            return self._count([(topic, stamp, data)] + self._on_clock(src, stamp))
        if topic in STAMPED and stamp is not None:
            return self._count([(topic, stamp, data)])
        self.pending.append((src, topic, data))
        return []

    def note_sequence(self, topic: str, seq: int) -> None:
        """Take the sequence number of a message that is not placed (a repeat, dropped)."""
        if seq:
            self.last_seq[topic] = max(seq, self.last_seq.get(topic, 0))

    def finish(self) -> list[tuple[str, int, bytes]]:
        """Place everything still held (the end of the recording)."""
        self._recover(None)
        return self._count(self._release(None))

    def report(self) -> dict:
        """Return what was lost or could not be placed for sure (empty when nothing was)."""
        missing, extra = self.completeness()
        return {'lost': dict(self.lost), 'uncertain': dict(self.uncertain),
                'recovered_from_clock_ns': list(self.recovered),
                'holes_ns': [(h.stamp_a, h.stamp_b) for h in self.holes],
                'lost_before_first': dict(self.lost_first),
                'missing': missing, 'extra': extra}

    def exact(self) -> bool:
        """Return True when every state has every answer, all placed for sure, none lost."""
        missing, extra = self.completeness()
        return not (self.lost or self.uncertain or self.recovered or self.holes or missing
                    or extra)

    def states(self) -> list[int]:
        """Return the stamps of the states on the timeline [ns], sorted."""
        return sorted(set(self.stamp))

    def completeness(self) -> tuple[dict, dict]:
        """
        Return (missing, extra): per topic, the states without its answer, and with several.

        Each is ``{topic: {'count': n, 'first_ns': a, 'last_ns': b}}`` over the states on the
        timeline (``answers`` at every state, ``after_step`` at every state but the last):
        the states judged already and those since.
        """
        last = max(self.stamp) if self.stamp else None
        found: dict[tuple[str, str], dict] = {k: dict(v) for k, v in self.judged.items()}
        for topic in (*self.answers, *self.after_step):
            counts = self.placed.get(topic, Counter())
            start = self.judged_idx.get(topic, 0)
            for s in sorted(set(self.stamp[start:])):
                if topic in self.after_step and s == last:
                    continue
                _note(found, topic, s, counts[s])
        missing = {t: v for (kind, t), v in sorted(found.items()) if kind == 'missing'}
        extra = {t: v for (kind, t), v in sorted(found.items()) if kind == 'extra'}
        return missing, extra

    def _settle(self) -> None:
        """Judge and drop the answer counts of the states each topic has placed past."""
        for topic in (*self.answers, *self.after_step):
            limit = self.last_placed.get(topic)
            if limit is None:
                continue
            counts = self.placed.get(topic, Counter())
            i = self.judged_idx.get(topic, 0)
            prev = None
            while i < len(self.stamp) and self.stamp[i] < limit:
                s = self.stamp[i]
                i += 1
                if s != prev:
                    prev = s
                    _note(self.judged, topic, s, counts.pop(s, 0))
            self.judged_idx[topic] = i
            if prev is not None:
                for key in [k for k in counts if k <= prev]:
                    del counts[key]       # placed before the first state (log time 0)

    # --- internals ---------------------------------------------------------------------------
    def _count(self, placed: list[tuple[str, int, bytes]]) -> list[tuple[str, int, bytes]]:
        """Count what is placed at which state (for :meth:`completeness`); return it."""
        for topic, log_time, _ in placed:
            if topic in self.answers or topic in self.after_step:
                self.placed.setdefault(topic, Counter())[log_time] += 1
                self.last_placed[topic] = max(log_time, self.last_placed.get(topic, log_time))
        return placed

    def _sequence(self, topic: str, seq: int) -> int:
        """Count the messages a publication sequence-number gap says were lost."""
        last = self.last_seq.get(topic)
        gap = 0
        if seq and last is None and seq > 1:
            # A writer numbers from 1: the first message seen says how many came before it.
            self.lost_first[topic] += seq - 1
            self.lost[topic] += seq - 1
        elif seq and last is not None and seq > last + 1:
            gap = seq - last - 1
            self.lost[topic] += gap
        if seq:
            self.last_seq[topic] = max(seq, last or 0)
        return gap

    def _insert(self, src: int, stamp: int) -> None:
        k = bisect.bisect_right(self.src, src)
        self.src.insert(k, src)
        self.stamp.insert(k, stamp)

    def _on_state(self, src: int, stamp: int, gap: int) -> list[tuple[str, int, bytes]]:
        self.odom_stamps.add(stamp)
        self.clocks.pop(stamp, None)
        if gap and self.last_odom is not None:
            self.holes.append(_Hole(self.last_odom[0], src, self.last_odom[1], stamp, gap))
        self.last_odom = (src, stamp)
        self._insert(src, stamp)
        if len(self.stamp) % SETTLE_EVERY == 0:
            self._settle()
        if len(self.odom_stamps) > 2 * KEEP_STAMPS:
            self.odom_kept_from = sorted(self.odom_stamps)[-KEEP_STAMPS]
            self.odom_stamps = {s for s in self.odom_stamps if s >= self.odom_kept_from}
        self._recover(stamp)
        self.frontier[STATE] = max(self.frontier.get(STATE, src), src)
        return self._release(self._front())

    def _on_clock(self, src: int, stamp: int) -> list[tuple[str, int, bytes]]:
        old = self.odom_kept_from is not None and stamp < self.odom_kept_from
        if stamp not in self.odom_stamps and not old:
            self.clocks[stamp] = src
            if self.last_odom is not None:
                self._recover(self.last_odom[1])
        self.frontier[CLOCK] = max(self.frontier.get(CLOCK, src), src)
        if STATE not in self.frontier:
            return []          # nothing is placed before the first state
        return self._release(self._front())

    def _recover(self, before_stamp: int | None) -> None:
        """Put on the timeline the /clock states whose /odom is lost (/odom went past them)."""
        for st in sorted(self.clocks):
            if before_stamp is not None and st >= before_stamp:
                break
            self._insert(self.clocks.pop(st), st)
            self.recovered.append(st)
            for h in self.holes:
                if h.stamp_a < st < h.stamp_b:
                    h.missing -= 1
            self.holes = [h for h in self.holes if h.missing > 0]

    def _front(self) -> int:
        """Return the source time before which every state sent has arrived (or is lost)."""
        return min(self.frontier.values())

    def _release(self, before_src: int | None) -> list[tuple[str, int, bytes]]:
        out, keep = [], []
        for src, topic, data in self.pending:
            if before_src is not None and src >= before_src:
                keep.append((src, topic, data))
                continue
            k = bisect.bisect_right(self.src, src) - 1
            if any(h.src_a < src < h.src_b for h in self.holes):
                self.uncertain[topic] += 1
            out.append((topic, self.stamp[k] if k >= 0 else 0, data))
        self.pending = keep
        return out


def _note(found: dict, topic: str, stamp: int, count: int) -> None:
    """Add a state with ``count`` answers on ``topic`` to ``found`` if it is missing or extra."""
    kind = 'missing' if count == 0 else 'extra' if count > 1 else None
    if kind is None:
        return
    m = found.get((kind, topic))
    if m is None:
        found[(kind, topic)] = {'count': 1, 'first_ns': stamp, 'last_ns': stamp}
    else:
        m['count'] += 1
        m['first_ns'] = min(m['first_ns'], stamp)
        m['last_ns'] = max(m['last_ns'], stamp)


#: What :class:`FirstState` is doing: holding the first state's messages, or passing all.
PROBE, PASS = 'probe', 'pass'


@dataclass
class FirstState:
    """
    The recorder's start: one copy of the first state, its repeats dropped (pure).

    The sim's watchdog republishes its initial state (with its /clock) while no command has
    come, and the chain answers each repeat alike (a step of 0 s). So this holds every
    message of the ``repeated`` topics until the next state's /odom arrives. From then on a
    message of the first state (a stamped one by its stamp, an unstamped one sent before the
    next state's source time) goes on only as the first of its topic; the others are repeats,
    also when they arrive later. The sim does not wait for this recorder, which may lag:
    nothing is judged a repeat before the next state says where the first one ended.

    :meth:`on_message` returns actions in order: ``(True, msg)`` to place ``msg`` (a
    ``(topic, src, data, stamp, seq)`` tuple), ``(False, msg)`` to only take its sequence
    number (:meth:`StepPlacer.note_sequence`). The copy of the first state goes on with
    number 0 after its own number is taken: a repeat the recorder missed before it is not a
    loss (a first state without the answer is: the placer names it).
    """

    repeated: tuple[str, ...]
    stamped: tuple[str, ...] = (STATE, CLOCK, *STAMPED)
    phase: str = PROBE
    stamp0: int | None = None        #: stamp of the first state [ns]
    next_src: int | None = None      #: source time of the next state's /odom [ns]
    held: list[tuple] = field(default_factory=list)
    seen: set = field(default_factory=set)       #: topics whose first-state copy went on
    dropped: Counter = field(default_factory=Counter)

    def on_message(self, topic: str, src: int, data: bytes, stamp: int | None,
                   seq: int) -> list[tuple[bool, tuple]]:
        """Take one arrival; return the actions (place, message) in order."""
        msg = (topic, src, data, stamp, seq)
        if topic not in self.repeated:
            return [(True, msg)]
        if self.phase == PASS:
            return self._judge(msg)
        if topic == STATE:
            if self.stamp0 is None:
                self.stamp0 = stamp
            elif stamp != self.stamp0:
                self.phase, self.next_src = PASS, src
                out = []
                for m in sorted(self.held, key=lambda m: m[1]):
                    out += self._judge(m)
                self.held = []
                return out + [(True, msg)]
        self.held.append(msg)
        return []

    def give_up(self) -> list[tuple[bool, tuple]]:
        """Stop holding (the end of the recording): the held messages, judged as above."""
        out = []
        if self.phase == PROBE:
            self.phase = PASS
            for m in sorted(self.held, key=lambda m: m[1]):
                out += self._judge(m)
            self.held = []
        return out

    def _judge(self, msg: tuple) -> list[tuple[bool, tuple]]:
        """Pass a message, or drop it as a repeat of the first state."""
        topic, src, data, stamp, seq = msg
        if topic in self.stamped and stamp is not None:
            first = stamp == self.stamp0
        else:
            first = self.next_src is None or src < self.next_src
        if not first:
            return [(True, msg)]
        if topic in self.seen:
            self.dropped[topic] += 1
            return [(False, msg)]
        self.seen.add(topic)
        return [(False, msg), (True, (topic, src, data, stamp, 0))]
