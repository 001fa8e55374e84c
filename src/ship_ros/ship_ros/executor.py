"""
LeanExecutor: a single-threaded executor that rebuilds no more than it must for each wake.

rclpy 7.1's SingleThreadedExecutor, for every message, filters every entity of every node
through its callback group, enters each handle in an ExitStack, builds a new wait set, wraps the
callback in a Task (a coroutine), and then triggers its own guard condition twice, so that every
callback costs a second, empty pass through all of it: more Python per message than the node's
own work (profiled with ``VF_PROFILE_DIR``; the figures are in docs/benchmarks.md).

This executor waits on the same entities (subscriptions, timers, services, clients, guard
conditions, waitables, the executor's own guard and SIGINT guard) and runs what is ready
directly: a subscription's message is taken and handed to the callback, a timer is called, a
service request answered. Clients, waitables (QoS events, actions) and coroutine callbacks go
through rclpy's own Task machinery, unchanged, as do ``spin_until_future_complete`` and any
pending task. Callbacks run one at a time in the spinning thread, as with
SingleThreadedExecutor, so callback groups need no bookkeeping. An exception in a callback
propagates out of ``spin_once``, as with rclpy's executors.
"""

import inspect
from typing import Any

from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription
from rclpy.utilities import timeout_sec_to_nsec


class LeanExecutor(SingleThreadedExecutor):
    """Single-threaded executor with a direct path for subscriptions, timers and services."""

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Wait up to ``timeout_sec`` (None: forever) and run every callback that is ready."""
        if self._tasks:     # a coroutine or a future in progress: rclpy's machinery
            super().spin_once(timeout_sec)
            return
        if self._is_shutdown or not self._context.ok():
            return
        nodes = self.get_nodes()
        subs = [s for n in nodes for s in n.subscriptions]
        timers = [t for n in nodes for t in n.timers]
        services = [s for n in nodes for s in n.services]
        clients = [c for n in nodes for c in n.clients]
        guards = [g for n in nodes for g in n.guards] + [self._guard, self._sigint_gc]
        waitables = [(w, n) for n in nodes for w in n.waitables]
        extra = [w.get_num_entities() for w, _ in waitables]
        try:
            with self._context.handle:
                ws = _rclpy.WaitSet(len(subs) + sum(e.num_subscriptions for e in extra),
                                    len(guards) + sum(e.num_guard_conditions for e in extra),
                                    len(timers) + sum(e.num_timers for e in extra),
                                    len(clients) + sum(e.num_clients for e in extra),
                                    len(services) + sum(e.num_services for e in extra),
                                    sum(e.num_events for e in extra), self._context.handle)
                ws.clear_entities()
                for s in subs:
                    ws.add_subscription(s.handle)
                for c in clients:
                    ws.add_client(c.handle)
                for s in services:
                    ws.add_service(s.handle)
                for t in timers:
                    ws.add_timer(t.handle)
                for g in guards:
                    ws.add_guard_condition(g.handle)
                for w, _ in waitables:
                    w.add_to_wait_set(ws)
                ws.wait(timeout_sec_to_nsec(timeout_sec))
                if self._is_shutdown:
                    return
                if not self._context.ok():
                    raise ExternalShutdownException()
                ready_subs = set(ws.get_ready_entities('subscription'))
                ready_timers = set(ws.get_ready_entities('timer'))
                ready_services = set(ws.get_ready_entities('service'))
                ready_clients = set(ws.get_ready_entities('client'))
                ready_guards = set(ws.get_ready_entities('guard_condition'))
                ready_waitables = [(w, n) for w, n in waitables if w.is_ready(ws)]
        except InvalidHandle:
            return      # an entity or the context was destroyed meanwhile: next spin
        for t in timers:
            if t.handle.pointer in ready_timers:
                self._run_timer(t)
        for s in subs:
            if s.handle.pointer in ready_subs:
                self._run_subscription(s)
        for s in services:
            if s.handle.pointer in ready_services:
                self._run_service(s)
        for n in nodes:
            for g in n.guards:
                if g.handle.pointer in ready_guards and g.callback is not None:
                    self._run(g.callback)
            for c in n.clients:
                if c.handle.pointer in ready_clients:
                    self._via_task(c, n, self._take_client)
        for w, n in ready_waitables:
            self._via_task(w, n, self._take_waitable)

    def _run(self, callback: Any, *args: Any) -> Any:
        """Call ``callback``; a coroutine it returns becomes a task of this executor."""
        result = callback(*args)
        if inspect.iscoroutine(result):
            self.create_task(result)
            return None
        return result

    def _run_timer(self, tmr: Any) -> None:
        try:
            with tmr.handle:
                if not tmr.handle.is_timer_ready():   # rcl: a cancelled timer can show ready
                    return
                tmr.handle.call_timer()
        except InvalidHandle:
            return
        self._run(tmr.callback)

    def _run_subscription(self, sub: Any) -> None:
        try:
            with sub.handle:
                msg_info = sub.handle.take_message(sub.msg_type, sub.raw)
        except InvalidHandle:
            return
        if msg_info is None:
            return
        if sub._callback_type is Subscription.CallbackType.MessageOnly:
            self._run(sub.callback, msg_info[0])
        else:
            self._run(sub.callback, *msg_info)

    def _run_service(self, srv: Any) -> None:
        try:
            with srv.handle:
                request, header = srv.handle.service_take_request(srv.srv_type.Request)
        except InvalidHandle:
            return
        if header is None:
            return
        response = srv.callback(request, srv.srv_type.Response())
        if inspect.iscoroutine(response):
            raise TypeError('LeanExecutor: service %s has a coroutine callback; use '
                            'SingleThreadedExecutor' % getattr(srv, 'srv_name', srv))
        srv.send_response(response, header)

    def _via_task(self, entity: Any, node: Any, take: Any) -> None:
        """Run one entity's work through rclpy's Task machinery (clients, waitables)."""
        task = self._make_handler(entity, node, take)
        task()
        with self._tasks_lock:
            self._tasks = [t for t in self._tasks if not t[0].done()]
        if task.exception() is not None:
            raise task.exception()
