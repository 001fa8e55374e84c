"""
ROS_DOMAIN_ID claims on this machine: one flock per id (no rclpy).

Missions, tests and benchmarks run side by side on one machine; two of them on one domain would
hear each other. Whoever needs a domain claims one: :func:`claim_domain_id` takes the first id
of a range whose lock file no other process holds. run_mission and the benchmarks claim 10-101
and hold theirs for the life of the process; the in-process node tests claim 102-232 for one
test each (:class:`ship_testing.node_harness.RosHarness` releases it at close); scripts/with_env.sh
runs its command through ``python -m ship_common.domains CMD ...``, which claims one, exports
it as ROS_DOMAIN_ID and execs CMD with the lock held (an inherited descriptor) for its life.
"""

import fcntl
import os
import sys
from typing import IO

_HELD: dict[int | tuple[int, str], IO] = {}    #: id, or (id, namespace), -> its lock file
_NEXT: dict[tuple[int, int], int] = {}    #: where the next claim of a range starts


def domain_lock_path(domain_id: int, namespace: str = '') -> str:
    """
    Lock file of a ROS_DOMAIN_ID on this machine, or of one namespace on it.

    Two missions in two namespaces (run_mission --namespace) may share a domain: each locks
    (domain, namespace), not the domain.
    """
    ns = namespace.strip('/').replace('/', '+')
    return '/tmp/vf-path-following-domain-%d%s.lock' % (domain_id, '-ns-' + ns if ns else '')


def lock_domain_id(domain_id: int, namespace: str = '') -> bool:
    """Take the lock of ``domain_id`` until :func:`release_domain_id` or this process ends."""
    key = (domain_id, namespace.strip('/')) if namespace.strip('/') else domain_id
    if key in _HELD:
        return False           # held here already: one claim per id, as across processes
    f = open(domain_lock_path(domain_id, namespace), 'w')
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        return False
    _HELD[key] = f
    return True


def release_domain_id(domain_id: int) -> None:
    """Give a claimed ``domain_id`` back (nothing if this process does not hold it)."""
    f = _HELD.pop(domain_id, None)
    if f is not None:
        f.close()


def claim_domain_id(first: int = 10, last: int = 101) -> int:
    """Claim a ROS_DOMAIN_ID in ``first..last`` no other process on this machine holds."""
    n = last - first + 1
    # Start from the process id (concurrent claimers spread over the range), then after the
    # last id this process claimed, so that an id given back is not taken again at once
    # (participants of the previous user may still be leaving the domain).
    start = _NEXT.get((first, last), os.getpid() % n)
    for i in range(n):
        dom = first + (start + i) % n
        if lock_domain_id(dom):
            _NEXT[(first, last)] = (dom - first + 1) % n
            return dom
    raise RuntimeError('no free ROS_DOMAIN_ID in %d..%d' % (first, last))


def main(argv: list[str] | None = None) -> int:
    """``python -m ship_common.domains CMD [ARG ...]``: run CMD on a claimed ROS_DOMAIN_ID."""
    cmd = sys.argv[1:] if argv is None else argv
    if not cmd:
        print('usage: python -m ship_common.domains CMD [ARG ...]', file=sys.stderr)
        return 2
    try:
        dom = claim_domain_id()
    except RuntimeError as exc:
        print('domains: %s' % exc, file=sys.stderr)
        return 1
    os.set_inheritable(_HELD[dom].fileno(), True)   # CMD holds the claim for its life
    os.environ['ROS_DOMAIN_ID'] = str(dom)
    try:
        os.execvp(cmd[0], cmd)
    except OSError as exc:
        print('domains: cannot run %s: %s' % (cmd[0], exc.strerror), file=sys.stderr)
        return 127
    return 0    # not reached: execvp replaced this process


if __name__ == '__main__':
    sys.exit(main())
