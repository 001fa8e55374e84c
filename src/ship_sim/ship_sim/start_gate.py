"""
The sim's start gate as an explicit state machine (pure: no rclpy).

A lockstep sim must not publish its first state before the chain that answers it is connected:
``waiting`` (until the graph is ready) -> ``settling`` (``start_delay`` of wall time, so that the
rest of the chain connects too) -> ``running``. A realtime sim does not wait for the graph (it
steps on a timer, as a ship does), only settles. While it waits, :func:`waiting_for` says for
what, in words a user can act on ("3 /odom subscribers (have 1)").
"""

from dataclasses import dataclass

WAITING = 'waiting'
SETTLING = 'settling'
RUNNING = 'running'


@dataclass(frozen=True)
class GateInputs:
    """What the gate looks at on the graph."""

    odom_subscribers: int     #: matched subscribers of /odom
    rudder_publishers: int    #: publishers of /rudder_cmd
    recorder_ready: bool      #: /recorder_ready was true
    fix_subscribers: int = 0  #: matched subscribers of /fix (the GNSS's, with publish_fix)


@dataclass(frozen=True)
class GateSettings:
    """When the graph counts as ready."""

    lockstep: bool = True          #: wait for the graph (lockstep) or only settle (realtime)
    min_subscribers: int = 3       #: /odom subscribers to wait for
    wait_for_recorder: bool = False  #: also wait for /recorder_ready
    start_delay: float = 0.5       #: wall time from ready to the first state [s]
    gnss: bool = False             #: the sim publishes /fix: also wait for its adapter


@dataclass(frozen=True)
class GateState:
    """Phase and when it began (wall time [s], monotonic)."""

    phase: str = WAITING
    since: float = 0.0


def waiting_for(inputs: GateInputs, settings: GateSettings) -> list[str]:
    """Return what the graph still lacks, one phrase each (empty when it is ready)."""
    if not settings.lockstep:
        return []
    missing = []
    if inputs.odom_subscribers < settings.min_subscribers:
        missing.append('%d /odom subscribers (have %d)'
                       % (settings.min_subscribers, inputs.odom_subscribers))
    if settings.gnss and inputs.fix_subscribers < 1:
        missing.append('a /fix subscriber, the navsat_adapter (have none)')
    if inputs.rudder_publishers < 1:
        missing.append('a /rudder_cmd publisher (have none)')
    if settings.wait_for_recorder and not inputs.recorder_ready:
        missing.append('/recorder_ready from the bag recorder')
    return missing


def gate_step(state: GateState, now: float, inputs: GateInputs,
              settings: GateSettings) -> GateState:
    """
    Advance the gate at wall time ``now`` [s]; return the new state.

    The graph is judged only while waiting: once settling, a subscriber that goes away does
    not stop the start (lockstep then steps on its timeout, as it would mid-mission).
    """
    if state.phase == WAITING:
        if not waiting_for(inputs, settings):
            state = GateState(SETTLING, now)
        else:
            return state
    if state.phase == SETTLING and now - state.since >= settings.start_delay:
        return GateState(RUNNING, now)
    return state
