"""
Child processes of a bring-up: lookup like ``ros2 run``, DDS kept local, no orphans.

Each node runs as its own process in its own session (so a terminal's Ctrl-C reaches only the
supervisor, which stops the children in order) with PR_SET_PDEATHSIG, so that even a
supervisor killed with SIGKILL takes its children with it.
"""

import ctypes
import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from typing import IO

from ship_common.resources import find_config_file

PR_SET_PDEATHSIG = 1


def executable(package: str, name: str) -> str:
    """Find ``<prefix>/lib/<package>/<name>`` through the ament index, as ros2 run does."""
    from ament_index_python.packages import get_package_prefix, PackageNotFoundError
    try:
        prefix = get_package_prefix(package)
    except PackageNotFoundError:
        raise FileNotFoundError("Package '%s' not found (is install/setup.bash sourced?)"
                                % package) from None
    path = os.path.join(prefix, 'lib', package, name)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError('No executable found: %s' % path)
    return path


#: The Fast DDS profile that binds every listening socket to 127.0.0.1 (config/dds).
LOOPBACK_PROFILE = 'fastdds_localhost.xml'
#: Variables naming a Fast DDS XML profile file: Fast DDS 3 reads the first, 2.x the second.
PROFILE_VARS = ('FASTDDS_DEFAULT_PROFILES_FILE', 'FASTRTPS_DEFAULT_PROFILES_FILE')


def loopback_profile() -> str | None:
    """
    Return the path of the loopback Fast DDS profile, or None if it is not installed.

    Looked up like the scenario files (:mod:`ship_common.resources`): the source tree's
    ``config/dds`` first, then the install's ``share/ship_bringup/dds``.
    """
    return find_config_file('dds', LOOPBACK_PROFILE)


def local_dds_env(domain_id: int, log_dir: str,
                  discovery_range: str | None = None) -> dict[str, str]:
    """
    Environment that keeps DDS on this machine: LOCALHOST discovery, domain, log folder.

    :param discovery_range: ROS_AUTOMATIC_DISCOVERY_RANGE to set; None keeps the caller's
        (LOCALHOST if unset). ROS_STATIC_PEERS passes through untouched.

    With LOCALHOST discovery (the default) it also names the loopback Fast DDS profile
    (:data:`PROFILE_VARS`), unless the user names a profile of their own, so that the nodes'
    sockets listen on 127.0.0.1 instead of 0.0.0.0. Another discovery range (SUBNET,
    ROS_STATIC_PEERS across machines) keeps Fast DDS's defaults.
    """
    env = dict(os.environ)
    if discovery_range is not None:
        env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = discovery_range
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_LOG_DIR'] = log_dir
    env['RCUTILS_COLORIZED_OUTPUT'] = '0'
    env['PYTHONUNBUFFERED'] = '1'
    profile = loopback_profile()
    if (env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST' and profile
            and not any(env.get(v) for v in PROFILE_VARS)):
        env.update({v: profile for v in PROFILE_VARS})
    return env


def adopt_dds_env(env: dict[str, str]) -> None:
    """
    Put the DDS part of ``env`` (from :func:`local_dds_env`) into this process's environment.

    For a tool that runs an rclpy node of its own beside the nodes it starts (run_mission's
    monitor, the benchmark's probe): discovery range, domain, log folder and the loopback
    profile, so that it meets them and listens where they do.
    """
    os.environ.update({k: env[k] for k in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_DOMAIN_ID',
                                           'ROS_LOG_DIR', *PROFILE_VARS) if k in env})


def _child_setup() -> None:
    libc = ctypes.CDLL('libc.so.6', use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    signal.signal(signal.SIGINT, signal.SIG_DFL)   # not inherited as ignored


@dataclass
class Child:
    """One started process and its log file."""

    name: str
    proc: subprocess.Popen
    log_path: str
    log: IO = field(repr=False)

    def tail(self, lines: int = 15) -> str:
        """Return the last lines of the process's output."""
        self.log.flush()
        try:
            with open(self.log_path, encoding='utf-8', errors='replace') as f:
                return ''.join(f.readlines()[-lines:])
        except OSError:
            return ''


def start(name: str, cmd: list[str], env: dict[str, str], log_dir: str) -> Child:
    """Start a child in its own session, output to ``<log_dir>/<name>.log``."""
    log_path = os.path.join(log_dir, name + '.log')
    log = open(log_path, 'w', encoding='utf-8')
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True,
                            preexec_fn=_child_setup)
    return Child(name, proc, log_path, log)


def stop(children: list[Child], deadline: float = 5.0) -> None:
    """SIGINT each child (in the given order), then SIGTERM, then SIGKILL past the deadline."""
    for c in children:
        if c.proc.poll() is None:
            try:
                os.killpg(c.proc.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
        end = time.monotonic() + deadline
        while c.proc.poll() is None and time.monotonic() < end:
            time.sleep(0.02)
    for sig in (signal.SIGTERM, signal.SIGKILL):
        alive = [c for c in children if c.proc.poll() is None]
        for c in alive:
            try:
                os.killpg(c.proc.pid, sig)
            except ProcessLookupError:
                pass
        end = time.monotonic() + 2.0
        while any(c.proc.poll() is None for c in alive) and time.monotonic() < end:
            time.sleep(0.02)
    for c in children:
        try:
            os.killpg(c.proc.pid, signal.SIGKILL)   # whatever the child itself started
        except (ProcessLookupError, PermissionError):
            pass
        c.proc.wait()
        c.log.close()
