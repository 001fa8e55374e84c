"""
Progress of a long tool on stderr: runs done of all, time so far and an estimate of the rest.

One line per update, ``TOOL: 5/24 runs, 12 s, about 45 s left[: WHAT]``, the estimate the
mean time per finished run times the runs left (none before the first run ends). At most
:data:`STEPS` lines for the whole work plus the last one: an update is written when the
count reaches a new 1/STEPS share of the total (every run while there are fewer than STEPS),
so a log holds a bounded number of lines whatever the number of runs. On a terminal the line
is rewritten in place (carriage return), elsewhere each update is a line of its own. Pure:
the clock and the stream are parameters (tests give their own).
"""

import sys
import time
from typing import Callable, TextIO

#: Most progress lines of one piece of work (besides the last).
STEPS = 100


def duration(seconds: float) -> str:
    """Return a duration for people: '8 s', '2 min 05 s', '1 h 03 min'."""
    s = int(round(max(seconds, 0.0)))
    if s < 60:
        return '%d s' % s
    if s < 3600:
        return '%d min %02d s' % (s // 60, s % 60)
    return '%d h %02d min' % (s // 3600, (s % 3600) // 60)


def progress_line(tool: str, done: int, total: int, elapsed: float, unit: str = 'runs',
                  what: str = '') -> str:
    """Return one progress line (no newline): count, time so far, estimate of the rest."""
    text = '%s: %d/%d %s, %s' % (tool, done, total, unit, duration(elapsed))
    if 0 < done < total:
        text += ', about %s left' % duration(elapsed / done * (total - done))
    elif done >= total:
        text += ', done'
    return text + (': %s' % what if what else '')


class Progress:
    """The progress of ``total`` runs of one tool, written to ``stream`` as they finish."""

    def __init__(self, tool: str, total: int, unit: str = 'runs', enabled: bool = True,
                 stream: TextIO | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.tool, self.total, self.unit, self.enabled = tool, max(int(total), 0), unit, enabled
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        self.t0 = clock()
        self.done = 0
        self._bucket = 0         # nothing written for 0 runs done
        self._open = False      # a line rewritten in place is waiting for its newline
        self.lines = 0          #: progress lines written

    def _step(self, done: int) -> int:
        return done * STEPS // self.total if self.total > STEPS else done

    def update(self, done: int, what: str = '') -> None:
        """Note that ``done`` runs have finished (``what``: the one that just did)."""
        self.done = max(self.done, min(int(done), self.total))
        bucket = self._step(self.done)
        if not self.enabled or bucket == self._bucket:
            return
        self._bucket = bucket
        line = progress_line(self.tool, self.done, self.total, self.clock() - self.t0,
                             self.unit, what)
        inplace = bool(getattr(self.stream, 'isatty', lambda: False)()) and not what
        if inplace:
            self.stream.write('\r' + line + '\x1b[K')
            self._open = True
        else:
            self.stream.write(('\n' if self._open else '') + line + '\n')
            self._open = False
        self.stream.flush()
        self.lines += 1

    def advance(self, n: int = 1, what: str = '') -> None:
        """Note that ``n`` more runs have finished."""
        self.update(self.done + n, what)

    def close(self) -> None:
        """End a line left open on a terminal."""
        if self._open:
            self.stream.write('\n')
            self.stream.flush()
            self._open = False
