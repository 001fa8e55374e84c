"""ROS_DOMAIN_ID claims: one holder per id across processes, given back, not reused at once."""

import subprocess
import sys

from ship_common.domains import (claim_domain_id, domain_lock_path, lock_domain_id,
                                 release_domain_id)

HOLD = ('import fcntl, sys, time\n'
        'f = open(sys.argv[1], "w"); fcntl.flock(f, fcntl.LOCK_EX)\n'
        'print("held", flush=True); time.sleep(30)\n')


def test_an_id_held_by_another_process_is_skipped_and_ours_is_given_back():
    first, last = 240, 242          # outside the ranges the suite uses
    holder = subprocess.Popen([sys.executable, '-c', HOLD, domain_lock_path(240)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        got = {claim_domain_id(first, last), claim_domain_id(first, last)}
        assert got == {241, 242}                      # 240 is the other process's
        assert not lock_domain_id(241)                # one claim per id in this process too
        try:
            claim_domain_id(first, last)
        except RuntimeError as exc:
            assert 'no free ROS_DOMAIN_ID in 240..242' in str(exc)
        else:
            raise AssertionError('a claim succeeded with every id held')
        release_domain_id(241)
        assert claim_domain_id(first, last) == 241    # given back: free again
    finally:
        holder.kill()
        holder.wait()
        for d in (240, 241, 242):
            release_domain_id(d)


def test_a_released_id_is_not_the_next_one_claimed():
    a = claim_domain_id(243, 246)
    release_domain_id(a)
    b = claim_domain_id(243, 246)
    release_domain_id(b)
    assert b != a


def test_the_command_line_runs_its_command_on_a_claimed_domain_that_it_holds():
    child = ('import os, sys, time\n'
             'print(os.environ["ROS_DOMAIN_ID"], flush=True); time.sleep(30)\n')
    proc = subprocess.Popen([sys.executable, '-m', 'ship_common.domains', sys.executable, '-c',
                             child], stdout=subprocess.PIPE, text=True)
    try:
        dom = int(proc.stdout.readline())
        assert 10 <= dom <= 101
        assert not lock_domain_id(dom)            # the command holds the claim
    finally:
        proc.kill()
        proc.wait()
    assert lock_domain_id(dom)                    # and it ends with the command
    release_domain_id(dom)
    bad = subprocess.run([sys.executable, '-m', 'ship_common.domains', 'no-such-command-x'],
                         capture_output=True, text=True)
    assert bad.returncode == 127
    assert bad.stderr == 'domains: cannot run no-such-command-x: No such file or directory\n'
    usage = subprocess.run([sys.executable, '-m', 'ship_common.domains'],
                           capture_output=True, text=True)
    assert usage.returncode == 2 and usage.stderr.startswith('usage:')
