"""LeanExecutor against rclpy's own: the same callbacks, services, timers; errors propagate."""

import threading
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rcl_interfaces.srv import SetParameters
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from ship_ros.executor import LeanExecutor
from ship_ros.node_support import make_executor


@pytest.fixture
def ctx():
    context = rclpy.Context()
    rclpy.init(args=[], context=context)
    yield context
    rclpy.try_shutdown(context=context)


def _spin_until(ex, cond, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end and not cond():
        ex.spin_once(timeout_sec=0.05)
    return cond()


def test_subscription_timer_service_and_parameter_service_run(ctx):
    node = Node('lean_a', context=ctx)
    other = Node('lean_b', context=ctx)
    node.declare_parameter('gain', 1.5)
    got = []
    node.create_subscription(Float64, '/lean_x', lambda m: got.append(m.data), 10)
    ticks = []
    node.create_timer(0.05, lambda: ticks.append(time.monotonic()))
    node.create_service(Trigger, '/lean_trigger',
                        lambda req, res: setattr(res, 'message', 'pong') or res)
    pub = other.create_publisher(Float64, '/lean_x', 10)
    ex = LeanExecutor(context=ctx)
    ex.add_node(node)
    ex.add_node(other)
    try:
        assert _spin_until(ex, lambda: pub.get_subscription_count() == 1)
        for v in (1.0, 2.0, 3.0):
            pub.publish(Float64(data=v))
        assert _spin_until(ex, lambda: len(got) == 3)
        assert got == [1.0, 2.0, 3.0]
        assert _spin_until(ex, lambda: len(ticks) >= 4)
        assert 0.03 < (ticks[-1] - ticks[0]) / (len(ticks) - 1) < 0.2
        # A client is served through rclpy's Task machinery, the service directly.
        cli = other.create_client(Trigger, '/lean_trigger')
        assert cli.wait_for_service(timeout_sec=60.0)
        fut = cli.call_async(Trigger.Request())
        assert _spin_until(ex, fut.done)
        assert fut.result().message == 'pong'
        # The parameter services (ros2 param set) still answer, and validation still applies.
        pcli = other.create_client(SetParameters, '/lean_a/set_parameters')
        assert pcli.wait_for_service(timeout_sec=60.0)
        req = SetParameters.Request(parameters=[Parameter('gain', value=2.5).to_parameter_msg()])
        fut = pcli.call_async(req)
        assert _spin_until(ex, fut.done)
        assert fut.result().results[0].successful
        assert node.get_parameter('gain').value == 2.5
    finally:
        ex.shutdown()
        node.destroy_node()
        other.destroy_node()


def test_an_exception_in_a_callback_propagates_out_of_spin_once(ctx):
    node = Node('lean_c', context=ctx)

    def boom(msg):
        raise RuntimeError('callback failed: %g' % msg.data)

    node.create_subscription(Float64, '/lean_boom', boom, 10)
    pub = node.create_publisher(Float64, '/lean_boom', 10)
    ex = LeanExecutor(context=ctx)
    ex.add_node(node)
    try:
        assert _spin_until(ex, lambda: pub.get_subscription_count() == 1)
        pub.publish(Float64(data=4.0))
        with pytest.raises(RuntimeError, match='callback failed: 4'):
            _spin_until(ex, lambda: False, timeout=3.0)
    finally:
        ex.shutdown()
        node.destroy_node()


def test_spin_returns_when_the_context_shuts_down(ctx):
    node = Node('lean_d', context=ctx)
    ex = LeanExecutor(context=ctx)
    ex.add_node(node)
    done = threading.Event()

    def spin():
        try:
            ex.spin()
        except rclpy.executors.ExternalShutdownException:
            pass
        done.set()

    t = threading.Thread(target=spin, daemon=True)
    t.start()
    time.sleep(0.2)
    rclpy.try_shutdown(context=ctx)
    assert done.wait(3.0), 'spin did not return after shutdown'
    node.destroy_node()


def test_make_executor_is_lean_unless_asked_for_rclpys(ctx, monkeypatch):
    monkeypatch.delenv('VF_EXECUTOR', raising=False)
    assert type(make_executor(ctx)) is LeanExecutor
    monkeypatch.setenv('VF_EXECUTOR', 'rclpy')
    assert type(make_executor(ctx)) is SingleThreadedExecutor
