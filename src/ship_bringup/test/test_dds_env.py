"""The DDS environment of a bring-up: LOCALHOST discovery listens on the loopback only."""

import os
import subprocess
import sys

from ship_bringup.processes import local_dds_env, loopback_profile, PROFILE_VARS

# A child with one node lists the UDP sockets of its own process: (address, port) pairs.
PROBE = r"""
import os, socket, struct, time
import rclpy
rclpy.init()
node = rclpy.create_node('dds_env_probe')
time.sleep(1.0)
mine = set()
for fd in os.listdir('/proc/self/fd'):
    try:
        link = os.readlink('/proc/self/fd/' + fd)
    except OSError:     # the listing's own descriptor, closed by now
        continue
    if link.startswith('socket:['):
        mine.add(link[8:-1])
with open('/proc/net/udp') as f:
    for line in f.readlines()[1:]:
        cols = line.split()
        if cols[9] in mine:
            addr, port = cols[1].split(':')
            print(socket.inet_ntoa(struct.pack('<I', int(addr, 16))), int(port, 16))
node.destroy_node()
rclpy.shutdown()
"""


def _env(tmp_path, **extra):
    clean = {k: v for k, v in os.environ.items()
             if k not in PROFILE_VARS and k != 'ROS_AUTOMATIC_DISCOVERY_RANGE'}
    clean.update(extra)
    old = os.environ.copy()
    os.environ.clear()
    os.environ.update(clean)
    try:
        return local_dds_env(231, str(tmp_path))
    finally:
        os.environ.clear()
        os.environ.update(old)


def test_localhost_discovery_names_the_loopback_profile(tmp_path):
    env = _env(tmp_path)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert loopback_profile() and os.path.isfile(loopback_profile())
    assert all(env[v] == loopback_profile() for v in PROFILE_VARS)


def test_other_ranges_and_a_users_own_profile_are_left_alone(tmp_path):
    env = _env(tmp_path, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET')
    assert not any(v in env for v in PROFILE_VARS)
    env = _env(tmp_path, FASTDDS_DEFAULT_PROFILES_FILE='/etc/mine.xml')
    assert env['FASTDDS_DEFAULT_PROFILES_FILE'] == '/etc/mine.xml'
    assert 'FASTRTPS_DEFAULT_PROFILES_FILE' not in env


def test_a_node_listens_on_127_0_0_1_only(tmp_path):
    env = _env(tmp_path)
    out = subprocess.run([sys.executable, '-c', PROBE], env=env, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    socks = [(a, int(p)) for a, p in (line.split() for line in out.stdout.splitlines())]
    # Domain 231: discovery and user unicast on 7400 + 250 * 231 + 10 + 2 i (+ 1).
    well_known = [s for s in socks if s[1] >= 7400 + 250 * 231]
    assert well_known and all(a == '127.0.0.1' for a, _ in well_known), socks
    # Every listening port (below the ephemeral range) is on the loopback. What is left on
    # other addresses are the send sockets of the rmw's own UDPv4 transport, on ephemeral
    # ports (docs/bringup.md, "DDS on the loopback").
    with open('/proc/sys/net/ipv4/ip_local_port_range') as f:
        ephemeral = int(f.read().split()[0])
    assert all(a == '127.0.0.1' for a, p in socks if p < ephemeral), socks
