"""The autopilot as a managed node: managed start, a refused configure, deactivate holds."""

import math

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from heading_autopilot.node import AutopilotNode
from ship_ros.ros_conversions import fill_odometry, heading_to_topic
from ship_testing.node_harness import RosHarness


#: The state each transition ends in (lifecycle_msgs/State ids).
GOAL = {Transition.TRANSITION_CONFIGURE: 2, Transition.TRANSITION_ACTIVATE: 3,
        Transition.TRANSITION_DEACTIVATE: 2, Transition.TRANSITION_CLEANUP: 1}


def _state(h):
    res = h.call(GetState, '/heading_autopilot/get_state', GetState.Request())
    assert res is not None
    return res.current_state


def _transition(h, tid):
    # Resent while no answer comes; an answer lost on the way counts if the node got there.
    req = ChangeState.Request(transition=Transition(id=tid))
    res = h.call(ChangeState, '/heading_autopilot/change_state', req, settled=lambda: (
        ChangeState.Response(success=True) if _state(h).id == GOAL[tid] else None))
    assert res is not None
    return res.success


def test_managed_start_waits_unconfigured_then_configures_and_activates():
    with RosHarness(AutopilotNode, [Parameter('autostart', value=False)]) as h:
        assert _state(h).label == 'unconfigured'
        assert not h.node.configured and not h.node.active
        assert _transition(h, Transition.TRANSITION_CONFIGURE)
        assert _state(h).label == 'inactive' and h.node.configured
        assert _transition(h, Transition.TRANSITION_ACTIVATE)
        assert _state(h).label == 'active' and h.node.active
        assert not _transition(h, Transition.TRANSITION_CLEANUP)     # refused: kept configured


def test_a_refused_parameter_fails_configure_with_the_reason():
    with RosHarness(AutopilotNode, [Parameter('autostart', value=False),
                                    Parameter('input_timeout', value=-1.0)]) as h:
        assert not _transition(h, Transition.TRANSITION_CONFIGURE)
        assert _state(h).label == 'unconfigured'
        assert 'input_timeout' in str(h.node.configure_error)


def test_deactivate_holds_rudder_amidships_at_once_and_for_every_state():
    # Sim time, as in a mission: input ages are judged on the stamps. On the wall clock the
    # stamps below (0-0.4 s) would be decades old, and the safe-output timer's amidships
    # commands (every 0.1 s wall) would mix with the answers counted here on a slow machine.
    with RosHarness(AutopilotNode, [Parameter('use_sim_time', value=True)]) as h:
        assert _state(h).label == 'active'       # autostart: active as with ros2 run
        odom = h.publisher(Odometry, '/odom')
        heading = h.publisher(Float64, '/heading_ref')
        cmds = h.listen(Float64, '/rudder_cmd')
        assert h.wait_matched(odom) and h.wait_matched(heading)
        east = Float64(data=heading_to_topic(math.radians(90.0)))
        for k in range(2):      # the reference filter starts at the heading: turn at step 2
            odom.publish(fill_odometry(Odometry(), k * 100_000_000, 0.0, 0.0, 0.0, 0.4, 0.0,
                                       0.0))
            heading.publish(east)
            assert h.spin_until(lambda: len(cmds) == k + 1)
        assert cmds[1].data > 0.0                 # a hard turn to starboard
        del cmds[0]
        assert _transition(h, Transition.TRANSITION_DEACTIVATE)
        assert h.spin_until(lambda: len(cmds) == 2)
        assert cmds[1].data == 0.0                # at once, without waiting for a state
        odom.publish(fill_odometry(Odometry(), 200_000_000, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
        heading.publish(east)
        assert h.spin_until(lambda: len(cmds) == 3)
        assert cmds[2].data == 0.0                # the next state: amidships
        assert _transition(h, Transition.TRANSITION_ACTIVATE)
        for k in (3, 4):        # the controller restarts from the measured heading
            odom.publish(fill_odometry(Odometry(), k * 100_000_000, 0.0, 0.0, 0.0, 0.4, 0.0,
                                       0.0))
            heading.publish(east)
            assert h.spin_until(lambda: len(cmds) == k + 1)
        assert cmds[3].data == 0.0 and cmds[4].data > 0.0     # steering again
