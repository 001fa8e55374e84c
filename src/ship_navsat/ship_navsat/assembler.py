"""
Which heading and velocity go with a fix (pure: no rclpy, no message types).

A GNSS driver publishes three topics: the fix, the compass heading and the velocity. The
adapter makes one odometry of each fix, from the three of one instant:

``exact``
    The three of the same stamp, in whatever order they arrive (the sim stamps all three with
    its state's time, as drivers that stamp with the fix's time do). Deterministic: in lockstep
    each state gives exactly one odometry, of exactly that state.
``latest``
    The newest heading and velocity at the fix, each no older than ``max_age`` before the fix
    (and not from its future); otherwise the fix is dropped with the reason.
"""

from collections import OrderedDict
from typing import Generic, Hashable, TypeVar

F = TypeVar('F')
H = TypeVar('H')
V = TypeVar('V')

FIX, HEADING, VELOCITY = 'fix', 'heading', 'velocity'
PARTS = (FIX, HEADING, VELOCITY)


class Assembler(Generic[F, H, V]):
    """Collects fixes, headings and velocities; returns complete triples (see module)."""

    def __init__(self, pairing: str = 'exact', max_age_ns: int = 500_000_000,
                 keep: int = 50) -> None:
        """Pair ``exact`` or ``latest``; keep at most ``keep`` incomplete stamps (exact)."""
        if pairing not in ('exact', 'latest'):
            raise ValueError('pairing must be exact or latest, not %r' % pairing)
        self.pairing, self.max_age_ns, self.keep = pairing, max_age_ns, keep
        self.slots: OrderedDict[Hashable, dict[str, object]] = OrderedDict()
        self.latest: dict[str, tuple[int, object]] = {}
        self.why = ''     #: why the last fix gave no triple ('' when it did or is waiting)

    def add(self, part: str, stamp_ns: int, item: object) -> tuple | None:
        """Take one message's content; return (stamp_ns, fix, heading, velocity) or None."""
        if part not in PARTS:
            raise ValueError('part must be one of %s' % ', '.join(PARTS))
        self.why = ''
        if self.pairing == 'exact':
            slot = self.slots.setdefault(stamp_ns, {})
            slot[part] = item
            self.slots.move_to_end(stamp_ns)
            if len(slot) == len(PARTS):
                del self.slots[stamp_ns]
                return (stamp_ns, slot[FIX], slot[HEADING], slot[VELOCITY])
            while len(self.slots) > self.keep:
                self.slots.popitem(last=False)
            return None
        if part != FIX:
            self.latest[part] = (stamp_ns, item)
            return None
        got = []
        for other in (HEADING, VELOCITY):
            if other not in self.latest:
                self.why = 'no %s yet' % other
                return None
            t, value = self.latest[other]
            age = stamp_ns - t
            if not 0 <= age <= self.max_age_ns:
                self.why = '%s %.3f s %s the fix' % (other, abs(age) * 1e-9,
                                                     'older than' if age > 0 else 'after')
                return None
            got.append(value)
        return (stamp_ns, item, got[0], got[1])
