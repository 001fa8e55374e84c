"""
SIGINT and SIGTERM end a tool or a node with its documented status, never a traceback.

Python raises KeyboardInterrupt wherever the main thread happens to be when SIGINT arrives.
Inside rclpy's message conversion (C++ calling back into Python) pybind11 turns it into
``RuntimeError: Unable to convert call argument`` (seen three times, also in the waypoint
manager at shutdown), so ``except KeyboardInterrupt`` alone misses it. The rule here: once a
signal has arrived, whatever exception ends the program is the signal's doing, and the program
ends with the signal's status and one line on stderr.

* :func:`install` takes SIGINT and SIGTERM with :func:`_on_signal`: the first one raises
  KeyboardInterrupt (:class:`Terminated` for SIGTERM) and is remembered; later ones are only
  remembered, so that clean-up (closing a bag, destroying nodes) is not cut short. It also
  restores a SIGINT inherited as ignored (a background job of a non-interactive shell), so
  that Ctrl-C works and the children a tool starts (run_mission) get SIGINT back: an ignored
  disposition survives exec, a handled one is reset to the default.
  Install it before ``rclpy.init``: rclpy's own C handler (which wakes the executors) calls
  the handler that was there before it, this one. Every executable installs it first thing in
  its ``main`` (through :func:`interruptible`, or ``ship_ros.node_support.run_node``);
  importing a package of the suite changes no signal disposition.
* :func:`interruptible` wraps a tool's ``main``: after a signal it prints ``PROG: interrupted
  (SIGINT)`` and returns 130 (SIGINT) or 143 (SIGTERM), the shell's 128 + signal number.
* :func:`signal_seen` says whether (and which) signal arrived, for node mains that end with
  their own status (``ship_ros.node_support.run_node``: 0).

Signals never land inside a write. :func:`deferred` marks a section that must not be cut
short (one message into a bag file, the summary at its close): a first signal inside it is
remembered, and its exception is raised when the outermost section ends, between two
writes. ``install(raising=False)`` takes SIGINT and SIGTERM with a handler that only
remembers them, for a program that polls :func:`signal_seen` between messages and then
finishes its file (the bag recorder): no exception is raised anywhere.
"""

import contextlib
import functools
import signal
import sys
from typing import Any, Callable

#: Exit status of a tool ended by a signal: 128 + signal number, as the shell reports it.
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}

_seen: list[int] = []
#: Depth of the :func:`deferred` sections the main thread is in.
_depth = [0]
#: The first signal arrived inside a deferred section: its exception is still to be raised.
_pending: list[int] = []


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like KeyboardInterrupt so that the same clean-up runs."""


def _exception(signum: int) -> KeyboardInterrupt:
    return Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def _on_signal(signum: int, frame: Any) -> None:
    first = not _seen
    _seen.append(signum)
    if first:
        if _depth[0]:
            _pending.append(signum)      # raised where the write section ends
            return
        raise _exception(signum)


def _on_signal_noted(signum: int, frame: Any) -> None:
    _seen.append(signum)


def install(raising: bool = True) -> dict[int, Any]:
    """
    Handle SIGINT and SIGTERM (first raises, later ones are remembered); see the module.

    ``raising=False``: every signal is only remembered (poll :func:`signal_seen`). Forgets
    the signals seen before; returns the previous handlers (for :func:`restore`).
    """
    _seen.clear()
    _pending.clear()
    handler = _on_signal if raising else _on_signal_noted
    return {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}


@contextlib.contextmanager
def deferred() -> Any:
    """
    Run the block whole: a signal's exception is raised after it, not inside it.

    With the raising handler (:func:`install`) a first SIGINT/SIGTERM that arrives inside
    the block is remembered and raised when the outermost deferred block ends (unless the
    block ends with an exception of its own). Outside an installed handler it only marks the
    block.
    """
    _depth[0] += 1
    try:
        yield
    except BaseException:  # noqa: B902 - the block's own exception goes on, the signal seen
        _depth[0] -= 1
        if not _depth[0]:
            _pending.clear()
        raise
    _depth[0] -= 1
    if not _depth[0] and _pending:
        raise _exception(_pending.pop())


def restore(previous: dict[int, Any]) -> None:
    """Put back the handlers :func:`install` replaced (a main called in-process, a test)."""
    for s, handler in previous.items():
        signal.signal(s, handler)


def note(signum: int) -> None:
    """Remember a signal taken by a handler of the caller's own (run_mission's)."""
    _seen.append(signum)


def signal_seen() -> int | None:
    """Return the first signal that arrived since :func:`install`, or None."""
    return _seen[0] if _seen else None


def signal_name(signum: int) -> str:
    """Return 'SIGINT' or 'SIGTERM' (the name of any signal number)."""
    return signal.Signals(signum).name


def interruptible(prog: str) -> Callable[[Callable[..., int]], Callable[..., int]]:
    """
    Wrap a tool's ``main``: a SIGINT or SIGTERM ends it with one line and 130 or 143.

    Any exception raised after a signal arrived counts as the signal (see the module); an
    exception with no signal before it propagates unchanged, and so does SystemExit.
    """
    def wrap(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def run(*args: Any, **kwargs: Any) -> int:
            previous = install()
            try:
                return main(*args, **kwargs)
            except BaseException as exc:  # noqa: B902 - after a signal, any exception is its
                sig = signal_seen()
                if sig is None and isinstance(exc, KeyboardInterrupt):
                    sig = signal.SIGINT
                if sig is None or (isinstance(exc, SystemExit) and not _seen):
                    raise
                print('%s: interrupted (%s)' % (prog, signal_name(sig)), file=sys.stderr)
                return STATUS.get(sig, 128 + int(sig))
            finally:
                restore(previous)
        return run
    return wrap
