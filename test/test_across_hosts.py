"""
System test: the suite on two "computers", two network namespaces joined by a veth pair.

Namespace A holds the ship (ship_sim) and its autopilot, namespace B the waypoint manager,
the guidance and the bag recorder, as on a vessel where the bridge and the steering gear
have computers of their own. Each namespace has only its loopback and its end of the veth
pair (10.231.N.1/30 and .2/30, addresses that exist only inside the namespaces the test
makes) with a multicast route on it, and no route out: all DDS traffic between the two
halves crosses the veth, and none leaves the namespaces. Discovery is
ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (multicast on the veth), transport UDPv4 only
(FASTDDS_BUILTIN_TRANSPORTS; see the test). short_two_legs (two legs, a leg switch, 1564
steps) must complete in lockstep with the same trajectory as the in-process runner (1e-9, as
test/test_system.py checks for the paper missions on one host): what this test adds is the
network between the halves, which a longer mission would only cross more often. Needs root
and ``ip netns`` (CI runs as root); skipped otherwise. Namespaces and processes are removed
afterwards, also on failure.
"""

import os
import re
import shutil
import subprocess
import tempfile
import time

import numpy as np
import pytest

from ship_lab.replay import load_series
from ship_bringup import processes
from ship_bringup.run_mission import node_command, recorder_command, start_node, STOP_ORDER
from ship_common.domains import claim_domain_id
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config

HOST_A = ('ship_sim', 'heading_autopilot')
HOST_B = ('waypoint_manager', 'vf_guidance', 'bag_recorder')
TIMEOUT_S = 180.0     # wall seconds for the whole mission


def _ip(*args, check=True):
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check,
                          timeout=30)


def _skip_reason():
    if os.geteuid() != 0:
        return 'needs root to create network namespaces (CI runs as root)'
    if shutil.which('ip') is None:
        return 'the ip command (iproute2) is not installed'
    try:
        _ip('netns', 'list')
    except (subprocess.SubprocessError, OSError) as exc:
        return '`ip netns` is not available: %s' % exc
    return ''


class Hosts:
    """Two namespaces joined by a veth pair; removed by ``close()``."""

    def __init__(self) -> None:
        tag = os.getpid() % 10000
        self.ns = ('vfa%d' % tag, 'vfb%d' % tag)
        self.dev = ('vfa%d' % tag, 'vfb%d' % tag)     # one end in each namespace
        net = tag % 250
        self.addr = ('10.231.%d.1' % net, '10.231.%d.2' % net)
        self.made: list[str] = []
        for ns in self.ns:
            _ip('netns', 'add', ns)
            self.made.append(ns)
        # Created inside A, its peer moved to B: nothing is ever made in the host namespace.
        _ip('-n', self.ns[0], 'link', 'add', self.dev[0], 'type', 'veth', 'peer', 'name',
            self.dev[1], 'netns', self.ns[1])
        for ns, dev, addr in zip(self.ns, self.dev, self.addr):
            _ip('-n', ns, 'addr', 'add', addr + '/30', 'dev', dev)
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
            _ip('-n', ns, 'link', 'set', dev, 'up')
            # Multicast (SUBNET discovery) goes out on the veth; without a route for it a
            # namespace's participants hear the other host only when it starts after them.
            _ip('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev)

    def prefix(self, host: int) -> tuple[str, ...]:
        """Command prefix that runs a process in namespace ``host`` (0: A, 1: B)."""
        return ('ip', 'netns', 'exec', self.ns[host])

    def veth_bytes(self, host: int) -> tuple[int, int]:
        """Return (rx, tx) bytes of the veth end in namespace ``host``."""
        base = '/sys/class/net/%s/statistics/' % self.dev[host]
        out = subprocess.run(['ip', 'netns', 'exec', self.ns[host], 'cat', base + 'rx_bytes',
                              base + 'tx_bytes'], capture_output=True, text=True, check=True)
        rx, tx = out.stdout.split()
        return int(rx), int(tx)

    def close(self) -> None:
        """Kill whatever still runs in the namespaces, then delete them (and the veth)."""
        for ns in self.made:
            pids = _ip('netns', 'pids', ns, check=False).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), 9)
                except (ProcessLookupError, ValueError):
                    pass
            _ip('netns', 'del', ns, check=False)
        self.made = []


@pytest.fixture(scope='module')
def two_hosts():
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    hosts = Hosts()
    try:
        yield hosts
    finally:
        hosts.close()
    assert not any(ns in _ip('netns', 'list').stdout for ns in hosts.ns)


def _wait_for(child, text, deadline):
    while time.monotonic() < deadline:
        if text in child.tail(50):
            return True
        if child.proc.poll() is not None:
            return False
        time.sleep(0.2)
    return False


def _wait_for_complete(child, end_s, deadline):
    """Wait until the recorder logs every answer in through ``end_s`` [s] or later."""
    pattern = re.compile(r'every per-step answer is in through t = ([0-9.]+) s')
    while time.monotonic() < deadline:
        if any(float(m) >= end_s - 0.05 for m in pattern.findall(child.tail(50))):
            return True
        if child.proc.poll() is not None:
            return False
        time.sleep(0.2)
    return False


def test_a_mission_across_two_hosts_matches_the_in_process_runner(two_hosts):
    cfg = load_config('short_two_legs')
    log_dir = tempfile.mkdtemp(prefix='vf-two-hosts-')
    bag = os.path.join(log_dir, 'bag')
    # Discovery across the veth; no loopback-only profile (with_env.sh names it for the
    # LOCALHOST suite).
    env = {k: v for k, v in processes.local_dds_env(claim_domain_id(), log_dir).items()
           if k not in processes.PROFILE_VARS}
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
    # UDP only: the namespaces share the host's /dev/shm, where Fast DDS's shared-memory
    # ports are named by port number alone, so a participant in A and one in B with the same
    # participant id (each namespace counts from 0) would share a shared-memory port. Two
    # real computers share no memory either.
    env['FASTDDS_BUILTIN_TRANSPORTS'] = 'UDPv4'
    # /odom subscribers the sim waits for: autopilot (A), waypoint manager, guidance and
    # recorder (B); and the recorder's /recorder_ready.
    sim_params = {'lockstep_min_subscribers': '4', 'wait_for_recorder': 'true'}
    commands = {name: node_command(name, cfg.path, sim_params)
                for name in HOST_A + HOST_B if name != 'bag_recorder'}
    commands['bag_recorder'] = recorder_command(bag, cfg.path)
    children = []
    t0 = time.monotonic()
    before = two_hosts.veth_bytes(0)
    try:
        for host, names in enumerate((HOST_A, HOST_B)):
            for name in names:
                children.append(start_node(name, commands[name], env, log_dir,
                                           two_hosts.prefix(host)))
        by_name = {c.name: c for c in children}
        done = _wait_for(by_name['waypoint_manager'], 'mission complete at t =',
                         t0 + TIMEOUT_S)
        wall = time.monotonic() - t0
        assert done, {c.name: c.tail() for c in children}
        dead = [c.name for c in children if c.proc.poll() is not None]
        assert not dead, {c.name: c.tail() for c in children}
        # The sim halts at the final state; its last messages cross the veth to the recorder
        # (run_mission waits for /recorder_complete): wait for the recorder to say it has
        # every answer through the state the in-process runner ends at.
        end_s = run_batch(cfg).end_time
        assert _wait_for_complete(by_name['bag_recorder'], end_s, time.monotonic() + 60.0), \
            by_name['bag_recorder'].tail()
        quiet = time.monotonic()
    finally:
        processes.stop(sorted(children, key=lambda c: STOP_ORDER.index(c.name)))
    rx, tx = (a - b for a, b in zip(two_hosts.veth_bytes(0), before))
    print('two hosts: mission complete after %.1f s wall, recorder complete %.1f s later; '
          'veth A rx %d B, tx %d B' % (wall, quiet - t0 - wall, rx, tx))
    # Every step crossed the veth: /odom from A to B, the heading and the command back to A.
    # Measured for the 1564 steps: 0.48 MB and 6.6 MB; at least 130 B and 1.3 kB a step.
    assert rx > 200_000 and tx > 2_000_000, (rx, tx)
    ros = load_series(bag).series
    ref = run_batch(cfg)
    assert len(ros) == len(ref)
    for col in ('x', 'y', 'psi', 'r', 'delta', 'delta_c', 'y_e', 'psi_d'):
        assert np.max(np.abs(ros[col] - ref[col])) < 1e-9, col
    assert ros.complete and ref.complete
    shutil.rmtree(log_dir, ignore_errors=True)
