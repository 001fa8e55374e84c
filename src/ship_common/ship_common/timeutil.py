"""
Sim time as integer nanoseconds and message stamps (pure).

The sim counts time in whole nanoseconds, so that stamps, the in-process runner and the nodes
all compute the same floats: t = to_seconds(*split_ns(k * period_ns)).
"""

NS_PER_S = 1_000_000_000


def seconds_to_ns(seconds: float) -> int:
    """Round seconds to whole nanoseconds."""
    return int(round(seconds * NS_PER_S))


def split_ns(ns: int) -> tuple[int, int]:
    """Split nanoseconds into (sec, nanosec) as in builtin_interfaces/Time."""
    return ns // NS_PER_S, ns % NS_PER_S


def to_seconds(sec: int, nanosec: int) -> float:
    """Stamp (sec, nanosec) to seconds: the one conversion every node and tool uses."""
    return sec + nanosec * 1e-9


def to_ns(sec: int, nanosec: int) -> int:
    """Stamp (sec, nanosec) to integer nanoseconds (a dictionary key for pairing)."""
    return sec * NS_PER_S + nanosec
