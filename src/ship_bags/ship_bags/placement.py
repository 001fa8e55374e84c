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
  the numbers count per publisher, so the caller passes 0 for topics with several).

:meth:`StepPlacer.report` says all of it; the recorder stores it in the bag.
"""

import bisect
from collections import Counter
from dataclasses import dataclass, field

STATE = '/odom'
CLOCK = '/clock'
#: Topics whose header stamp is the stamp of the state they answer.
STAMPED = ('/path_reference', '/ground_truth')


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

    src: list[int] = field(default_factory=list)      #: states' source timestamps, sorted
    stamp: list[int] = field(default_factory=list)    #: their stamps [ns]
    odom_stamps: set[int] = field(default_factory=set)
    clocks: dict[int, int] = field(default_factory=dict)   #: stamp -> src, /odom not seen
    frontier: dict[str, int] = field(default_factory=dict)  #: last src of /odom and /clock
    last_seq: dict[str, int] = field(default_factory=dict)
    pending: list[tuple[int, str, bytes]] = field(default_factory=list)
    holes: list[_Hole] = field(default_factory=list)
    lost: Counter = field(default_factory=Counter)
    uncertain: Counter = field(default_factory=Counter)
    recovered: list[int] = field(default_factory=list)
    last_odom: tuple[int, int] | None = None          #: (src, stamp) of the latest /odom

    def on_message(self, topic: str, src: int, data: bytes, stamp: int | None = None,
                   seq: int = 0) -> list[tuple[str, int, bytes]]:
        """
        Take one arrival; return the (topic, log time [ns], data) that can be written now.

        ``src``: the publisher's source timestamp [ns]; ``stamp``: the header stamp (/odom,
        /clock and :data:`STAMPED`); ``seq``: the publication sequence number (0: unknown).
        """
        gap = self._sequence(topic, seq)
        if topic == STATE:
            return [(topic, stamp, data)] + self._on_state(src, stamp, gap)
        if topic == CLOCK:
            return [(topic, stamp, data)] + self._on_clock(src, stamp)
        if topic in STAMPED and stamp is not None:
            return [(topic, stamp, data)]
        self.pending.append((src, topic, data))
        return []

    def finish(self) -> list[tuple[str, int, bytes]]:
        """Place everything still held (the end of the recording)."""
        self._recover(None)
        return self._release(None)

    def report(self) -> dict:
        """Return what was lost or could not be placed for sure (empty when nothing was)."""
        return {'lost': dict(self.lost), 'uncertain': dict(self.uncertain),
                'recovered_from_clock_ns': list(self.recovered),
                'holes_ns': [(h.stamp_a, h.stamp_b) for h in self.holes]}

    def exact(self) -> bool:
        """Return True when every message was placed for sure and none was lost."""
        return not (self.lost or self.uncertain or self.recovered or self.holes)

    # --- internals ---------------------------------------------------------------------------
    def _sequence(self, topic: str, seq: int) -> int:
        """Count the messages a publication sequence-number gap says were lost."""
        last = self.last_seq.get(topic)
        gap = 0
        if seq and last is not None and seq > last + 1:
            gap = seq - last - 1
            self.lost[topic] += gap
        if seq:
            self.last_seq[topic] = seq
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
        self._recover(stamp)
        self.frontier[STATE] = max(self.frontier.get(STATE, src), src)
        return self._release(self._front())

    def _on_clock(self, src: int, stamp: int) -> list[tuple[str, int, bytes]]:
        if stamp not in self.odom_stamps:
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
