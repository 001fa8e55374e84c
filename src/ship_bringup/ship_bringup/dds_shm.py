"""
Fast DDS shared-memory segments of a mission's processes, removed once they are dead.

Fast DDS (the rmw's shared-memory transport) gives each participant a segment
``/dev/shm/fastrtps_<id>`` and holds an exclusive ``flock`` on its lock file
``fastrtps_<id>_el`` for the participant's life; a clean shutdown removes both, a killed
process (SIGKILL, a crash) leaves them behind (measured: 10 of a killed mission's segments
after 5 minutes, about 1,100 over a day of test runs). Nothing in the process's name says
whose a segment is, but ``/proc/locks`` names the holder of each lock, by PID and inode.

So the supervisor notes, while its children live, which lock files they hold
(:func:`segments_held_by`), and once they are dead removes each such segment whose lock
nobody holds any more (:func:`remove_dead`): it takes the lock itself first, so a segment
that some live process (another mission, a user's node) holds is never touched. Port
segments (``fastrtps_port<N>``) are shared between processes and reused by port number; they
are left to Fast DDS.
"""

import fcntl
import os
import re

#: Where POSIX shared memory lives on Linux.
SHM_DIR = '/dev/shm'
#: A participant's segment (not a port's): fastrtps_ and 16 hex digits.
SEGMENT = re.compile(r'^fastrtps_[0-9a-f]{16}$')
LOCK_SUFFIX = '_el'


def _lock_holders(locks_text: str) -> dict[int, set[int]]:
    """Map inode -> PIDs holding a FLOCK on it, from the text of /proc/locks."""
    out: dict[int, set[int]] = {}
    for line in locks_text.splitlines():
        fields = line.split()
        # "1: FLOCK  ADVISORY  WRITE 30363 00:1f:106022 0 EOF" ("->" marks a waiter)
        if len(fields) < 6 or fields[1] != 'FLOCK' or fields[0] == '->':
            continue
        try:
            pid = int(fields[4])
            inode = int(fields[5].split(':')[2])
        except (ValueError, IndexError):
            continue
        out.setdefault(inode, set()).add(pid)
    return out


def segments_held_by(pids: set[int], folder: str = SHM_DIR,
                     locks_path: str = '/proc/locks') -> set[str]:
    """Return the participant segments (names in ``folder``) whose lock a PID of ``pids`` holds."""
    try:
        with open(locks_path, encoding='ascii', errors='replace') as f:
            holders = _lock_holders(f.read())
        names = os.listdir(folder)
    except OSError:
        return set()
    found = set()
    for name in names:
        base = name[:-len(LOCK_SUFFIX)]
        if not (name.endswith(LOCK_SUFFIX) and SEGMENT.match(base)):
            continue
        try:
            inode = os.stat(os.path.join(folder, name)).st_ino
        except OSError:
            continue
        if holders.get(inode, set()) & pids:
            found.add(base)
    return found


def remove_dead(segments: set[str], folder: str = SHM_DIR) -> list[str]:
    """
    Remove each segment of ``segments`` whose lock file no live process holds; return them.

    The lock is taken (non-blocking) before anything is removed and held while removing, so a
    segment in use is left alone.
    """
    removed = []
    for base in sorted(segments):
        lock = os.path.join(folder, base + LOCK_SUFFIX)
        try:
            fd = os.open(lock, os.O_RDONLY)
        except OSError:
            continue            # gone already (a clean shutdown)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue        # held: its process lives
            for path in (os.path.join(folder, base), lock):
                try:
                    os.remove(path)
                except FileNotFoundError:
                    pass
            removed.append(base)
        finally:
            os.close(fd)
    return removed
