"""
Helpers for in-process node tests: an isolated rclpy context and a probe node.

Each :class:`RosHarness` has its own Context on a ROS_DOMAIN_ID it claims for the test
(:mod:`ship_common.domains`, 102-232), so tests run in parallel (colcon, several test runs,
bring-ups) do not hear each other. Discovery stays on
this machine when ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST is set (scripts/with_env.sh sets it;
a harness sets it too if it is missing, when it is made, not at import).
"""

import os
import time
from typing import Any, Callable

import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ship_common.domains import claim_domain_id, release_domain_id
from ship_ros.node_support import make_executor
from ship_ros.service_call import call_service

#: The default deadline of every wait [s]: one only a hung node reaches.
HANG_S = 60.0


class RosHarness:
    """A context, an executor, a probe node, and the node under test."""

    def __init__(self, node_factory: Callable[..., Node] | None = None,
                 parameter_overrides: list | None = None) -> None:
        # Discovery stays on this machine even when the caller did not say so.
        os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        self.context = rclpy.Context()
        # A domain of its own, claimed (above the 10-101 bring-ups take), for this test only.
        self.domain_id = claim_domain_id(102, 232)
        self.executor = None
        self.probe = None
        self.node = None
        self.received: dict[str, list] = {}
        try:
            rclpy.init(args=[], context=self.context, domain_id=self.domain_id,
                       signal_handler_options=SignalHandlerOptions.NO)
            self.executor = make_executor(self.context)   # the nodes' own (LeanExecutor)
            self.probe = Node('test_probe', context=self.context)
            self.executor.add_node(self.probe)
            if node_factory is not None:
                self.node = node_factory(context=self.context,
                                         parameter_overrides=parameter_overrides or [])
                self.executor.add_node(self.node)
        except BaseException:
            # A node that refuses its parameters (or any failure here) still gives back the
            # context and the claimed domain: the caller never gets a harness to close.
            self.close()
            raise

    def listen(self, msg_type: Any, topic: str, qos: Any = 10) -> list:
        """Subscribe the probe to ``topic``; return the list the messages go to."""
        box = self.received.setdefault(topic, [])
        self.probe.create_subscription(msg_type, topic, box.append, qos)
        return box

    def publisher(self, msg_type: Any, topic: str, qos: Any = 10) -> Any:
        """Create a probe publisher."""
        return self.probe.create_publisher(msg_type, topic, qos)

    def spin_until(self, cond: Callable[[], bool], timeout: float = HANG_S) -> bool:
        """
        Spin until ``cond()`` is true or the timeout [s] passes; return cond().

        The default deadline is one only a hang reaches (:data:`HANG_S`), not a margin: a
        loaded machine may starve a test for seconds.
        """
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if cond():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return cond()

    def spin_for(self, seconds: float) -> None:
        """Spin for a while."""
        self.spin_until(lambda: False, seconds)

    def wait_matched(self, pub: Any, count: int = 1, timeout: float = HANG_S) -> bool:
        """Wait until a probe publisher has ``count`` subscribers."""
        return self.spin_until(lambda: pub.get_subscription_count() >= count, timeout)

    def call(self, srv_type: Any, name: str, request: Any, timeout: float = HANG_S,
             settled: Callable[[], Any] | None = None) -> Any:
        """
        Call a service from the probe, resent while no answer comes; None past ``timeout``.

        :func:`ship_ros.service_call.call_service`: a first answer can be lost while the
        server has not yet discovered the probe; ``settled`` says whether a request whose
        answer was lost took effect (then its return value is the response).
        """
        return call_service(self.probe, lambda s: self.executor.spin_once(timeout_sec=s),
                            srv_type, name, request, timeout, settled=settled)

    def close(self) -> None:
        """Destroy everything and give the domain back, whatever fails on the way (idempotent)."""
        try:
            if self.executor is not None:
                self.executor.shutdown()
            if self.node is not None:
                self.node.destroy_node()
            if self.probe is not None:
                self.probe.destroy_node()
        finally:
            self.executor = self.node = self.probe = None
            try:
                rclpy.try_shutdown(context=self.context)
            finally:
                release_domain_id(self.domain_id)

    def __enter__(self) -> 'RosHarness':
        """Enter the context manager."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close on exit."""
        self.close()
