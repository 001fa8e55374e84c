"""
A node's inputs: their time, their age, and which ones belong together (pure, no rclpy).

Time is carried by the data. The sim stamps each /odom with the sim time of its state and
publishes /clock only now and then (``clock_publish_period``), so a node clock driven by
/clock can lag the data by up to that period. :class:`DataClock` therefore takes "now" as the
later of the node clock and the stamp of the newest accepted odometry: in lockstep the data
leads and the clock adds nothing; on a real ship (wall clock, ``use_sim_time`` false) the clock
leads and a dead sensor still ages. :class:`InputWatchdog` says which inputs are older than a
timeout on that time. :class:`StampPairer` and :class:`FreshPair` decide when a node has the
inputs of one instant: by equal stamps (guidance: /odom with its /path_reference), or one fresh
message of each (autopilot: /odom with the /heading_ref that answers it, which has no stamp).
"""

from collections import OrderedDict
from typing import Generic, Hashable, Sequence, TypeVar

A = TypeVar('A')
B = TypeVar('B')


def is_stale(last: float | None, now: float, timeout: float) -> bool:
    """
    Return True when an input last seen at ``last`` [s] is older than ``timeout`` [s] at ``now``.

    Never seen (None) is stale; a NaN age is stale too (the comparison is written so that NaN
    fails it).
    """
    return last is None or not now - last <= timeout


class DataClock:
    """
    "Now" [s] as a node's data tells it: max(node clock, stamp of the newest accepted odometry).

    ``saw(t)`` records the stamp of each accepted odometry message (the stamp guard has passed
    it, so it is finite and close to the previous one; after a real jump back, a restarted sim,
    it follows the new stamps). ``now(clock_now)`` gives the time to judge ages by.
    """

    def __init__(self) -> None:
        """Start with no stamp: now is the node clock."""
        self.stamp: float | None = None

    def saw(self, t: float) -> None:
        """Record the stamp [s] of an accepted odometry message."""
        self.stamp = t

    def now(self, clock_now: float) -> float:
        """Return the time [s] to judge input ages by, given the node clock's ``clock_now``."""
        return clock_now if self.stamp is None else max(clock_now, self.stamp)


class InputWatchdog:
    """
    Ages of named inputs on a :class:`DataClock`; which are stale (pure).

    ``fed(name, t)`` notes that input ``name`` arrived (good) at time ``t`` [s]; ``stale(now,
    timeout)`` lists the inputs older than ``timeout``, in the order they were declared. An input
    never fed is counted from the first time any input was fed, so that a node waiting at the
    start (lockstep: sim time standing still) is never taken for a dead source; before any
    input, nothing is stale.
    """

    def __init__(self, names: Sequence[str]) -> None:
        """Watch the inputs ``names`` (declaration order is report order)."""
        self.names = tuple(names)
        self.last: dict[str, float | None] = {n: None for n in self.names}
        self.start: float | None = None

    def fed(self, name: str, t: float) -> None:
        """Note that input ``name`` arrived at ``t`` [s]."""
        self.last[name] = t
        if self.start is None:
            self.start = t

    def stale(self, now: float, timeout: float) -> list[str]:
        """Return the inputs older than ``timeout`` [s] at ``now`` [s]."""
        if self.start is None:
            return []
        return [n for n in self.names
                if is_stale(self.start if self.last[n] is None else self.last[n], now, timeout)]


class StampPairer(Generic[A, B]):
    """
    Pairs two inputs by equal stamps, whatever order they arrive in (pure).

    ``add_a(key, a)`` returns the waiting B of the same key (and forgets both), or keeps ``a``
    and returns None; ``add_b`` likewise. At most ``keep`` unpaired items are kept per side, the
    oldest forgotten first, so that an input whose partner never comes cannot grow without bound.
    """

    def __init__(self, keep: int = 50) -> None:
        """Keep at most ``keep`` unpaired items per side."""
        self.keep = keep
        self.a: OrderedDict[Hashable, A] = OrderedDict()
        self.b: OrderedDict[Hashable, B] = OrderedDict()

    def add_a(self, key: Hashable, a: A) -> B | None:
        """Take an A; return its B if that came first."""
        return self._add(self.a, self.b, key, a)

    def add_b(self, key: Hashable, b: B) -> A | None:
        """Take a B; return its A if that came first."""
        return self._add(self.b, self.a, key, b)

    def _add(self, mine: OrderedDict, theirs: OrderedDict, key: Hashable, item: object
             ) -> object | None:
        partner = theirs.pop(key, None)
        if partner is not None:
            return partner
        mine[key] = item
        mine.move_to_end(key)
        while len(mine) > self.keep:
            mine.popitem(last=False)
        return None


class FreshPair(Generic[A, B]):
    """
    One fresh A with one fresh B, whichever arrives second (pure).

    ``put_a`` / ``put_b`` store the latest of each; they return the pair (and mark both used)
    once both are fresh, else None. ``clear()`` marks both used (a safe output, a restart).
    """

    def __init__(self) -> None:
        """Start with neither input."""
        self.a: A | None = None
        self.b: B | None = None
        self.fresh_a = self.fresh_b = False

    def put_a(self, a: A) -> tuple[A, B] | None:
        """Take a fresh A; return (A, B) when a fresh B is waiting."""
        self.a, self.fresh_a = a, True
        return self._pair()

    def put_b(self, b: B) -> tuple[A, B] | None:
        """Take a fresh B; return (A, B) when a fresh A is waiting."""
        self.b, self.fresh_b = b, True
        return self._pair()

    def clear(self) -> None:
        """Mark both inputs as used: the next pair needs a new message of each."""
        self.fresh_a = self.fresh_b = False

    def _pair(self) -> tuple[A, B] | None:
        if not (self.fresh_a and self.fresh_b):
            return None
        self.clear()
        assert self.a is not None and self.b is not None
        return self.a, self.b
