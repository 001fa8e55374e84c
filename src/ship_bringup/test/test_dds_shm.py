"""The Fast DDS shared-memory segments of dead children are removed, and nothing else."""

import os
import signal
import subprocess
import sys

from ship_bringup.dds_shm import remove_dead, segments_held_by

OURS = 'fastrtps_00000000000000aa'
OTHERS = 'fastrtps_00000000000000bb'     # a segment of a process that is not our child
PORT = 'fastrtps_port7413'

HOLDER = """
import fcntl, os, sys
folder, name = sys.argv[1], sys.argv[2]
fd = os.open(os.path.join(folder, name + '_el'), os.O_CREAT | os.O_RDONLY, 0o666)
fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)       # as Fast DDS's RobustExclusiveLock
open(os.path.join(folder, name), 'w').close()
print('locked', flush=True)
sys.stdin.read()
"""


def _touch(folder, *names):
    for n in names:
        open(os.path.join(folder, n), 'w').close()


def test_only_the_dead_childs_own_segment_goes(tmp_path):
    folder = str(tmp_path)
    _touch(folder, OTHERS, OTHERS + '_el', PORT, PORT + '_el')
    child = subprocess.Popen([sys.executable, '-c', HOLDER, folder, OURS],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline() == 'locked\n'
        held = segments_held_by({child.pid}, folder)
        assert held == {OURS}
        # Alive: its lock is held, nothing is removed.
        assert remove_dead(held, folder) == []
        assert os.path.exists(os.path.join(folder, OURS))
        child.send_signal(signal.SIGKILL)           # no clean shutdown: the files stay
        child.wait()
        assert os.path.exists(os.path.join(folder, OURS + '_el'))
        assert remove_dead(held, folder) == [OURS]
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    left = sorted(os.listdir(folder))
    assert left == sorted([OTHERS, OTHERS + '_el', PORT, PORT + '_el'])


def test_segments_of_other_processes_are_not_ours(tmp_path):
    folder = str(tmp_path)
    _touch(folder, OTHERS, OTHERS + '_el')
    assert segments_held_by({os.getpid()}, folder) == set()
    assert remove_dead(set(), folder) == []
    assert remove_dead({'fastrtps_00000000000000cc'}, folder) == []    # gone already
