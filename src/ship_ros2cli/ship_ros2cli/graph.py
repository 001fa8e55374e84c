"""The verbs' own node on the graph (as ros2cli's DirectNode), their error, and name helpers."""

import os
import time
from typing import Any

from ship_ros.service_call import call_service


class VerbError(Exception):
    """What a verb could not do: printed on stderr, exit status 1."""


# -- a node of our own on the graph -------------------------------------------------------------

class Graph:
    """An rclpy node in a context of its own, for the verbs (like ros2cli's DirectNode)."""

    def __init__(self, spin_time: float = 3.5) -> None:
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('_ros2cli_%d' % os.getpid(), context=self.context,
                                      start_parameter_services=False)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.spin_time = spin_time

    def spin(self, seconds: float) -> None:
        """Process callbacks for ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(end - time.monotonic(), 0.0)))

    def settle(self) -> None:
        """Spin until the graph has not changed for ``spin_time`` seconds (at most 30 s)."""
        def snapshot() -> tuple:
            return (tuple(sorted(self.node.get_node_names_and_namespaces())),
                    tuple(sorted((n, tuple(t)) for n, t in self.node.get_topic_names_and_types())),
                    tuple(sorted(n for n, _t in self.node.get_service_names_and_types())))
        last, since = snapshot(), time.monotonic()
        end = since + 30.0
        while time.monotonic() - since < self.spin_time and time.monotonic() < end:
            self.spin(0.1)
            now = snapshot()
            if now != last:
                last, since = now, time.monotonic()

    def nodes(self) -> list[str]:
        """Return the full names of the nodes, sorted, ours left out."""
        me = self.node.get_fully_qualified_name()
        return sorted({(ns.rstrip('/') + '/' + n) for n, ns in
                       self.node.get_node_names_and_namespaces()} - {me})

    def call(self, srv_type: Any, name: str, request: Any, timeout: float,
             resend: bool = True, settled: Any = None) -> Any:
        """
        Call a service; VerbError when it is not there or does not answer.

        The request is sent again while no answer comes (a lost answer,
        :mod:`ship_ros.service_call`), unless ``resend`` is False.
        """
        if not self._wait_for(srv_type, name, timeout):
            raise VerbError('Waiting for service %s timed out' % name)
        res = call_service(self.node, self.spin, srv_type, name, request, timeout + 30.0,
                           resend=resend, settled=settled)
        if res is None:
            raise VerbError('no response from %s' % name)
        return res

    def _wait_for(self, srv_type: Any, name: str, timeout: float) -> bool:
        client = self.node.create_client(srv_type, name)
        try:
            end = time.monotonic() + timeout
            while not client.service_is_ready():
                if time.monotonic() > end:
                    return False
                self.spin(0.05)
            return True
        finally:
            self.node.destroy_client(client)

    def close(self) -> None:
        """Leave the graph."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def absolute(name: str) -> str:
    """Return ``name`` with a leading slash."""
    return name if name.startswith('/') else '/' + name


def hidden(name: str) -> bool:
    """Hidden topics and services (a leading underscore in a token) are not listed, as ros2cli."""
    return any(tok.startswith('_') for tok in name.split('/') if tok)


def print_names(names_and_types: list, show_hidden: bool, show_types: bool) -> None:
    """Print ``name`` or ``name [types]`` per entry, sorted, hidden names only if asked."""
    for name, types in sorted(names_and_types):
        if hidden(name) and not show_hidden:
            continue
        print('%s [%s]' % (name, ', '.join(types)) if show_types else name)


def need_node(g: Graph, node: str, timeout: float) -> str:
    """Return the full name of ``node`` once it is in the graph; VerbError after ``timeout``."""
    name = absolute(node)
    end = time.monotonic() + timeout
    while name not in g.nodes():
        if time.monotonic() > end:
            raise VerbError('Node not found')
        g.spin(0.1)
    return name
