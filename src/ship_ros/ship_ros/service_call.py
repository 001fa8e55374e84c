"""
A service call that survives DDS discovery: wait for the server, send, and resend.

A client sees a service as ready when it has discovered the server's request reader; the
server may not yet have discovered the client's response reader, and then its answer is lost
without a word (the asymmetry of discovery, as for topics). Waiting longer does not help: the
answer is gone. :func:`call_service` therefore waits for each answer a short while (1 s, then
2, 4, up to 8 s) and sends the request again until the deadline. The request is executed
again too, so a caller whose request is not idempotent passes ``settled``: a function that
says, before a resend, whether the first request already took effect (for a lifecycle
transition: the node is in the goal state), and returns the response to use.

Used by run_mission's monitor (lifecycle transitions), send_waypoints (the manager's
parameters) and the ``ros2`` verbs.
"""

import time
from typing import Any, Callable

#: First wait for an answer before a resend [s]; it doubles up to :data:`MAX_ATTEMPT_WAIT_S`.
FIRST_ATTEMPT_WAIT_S = 1.0
MAX_ATTEMPT_WAIT_S = 8.0


def call_service(node: Any, spin: Callable[[float], None], srv_type: type, name: str,
                 request: Any, timeout_s: float, resend: bool = True,
                 settled: Callable[[], Any] | None = None) -> Any:
    """
    Call service ``name`` of ``node``'s graph; return the response, or None past the deadline.

    :param node: an rclpy node (the client is created on it and destroyed at the end)
    :param spin: processes the node's callbacks for up to the given seconds
    :param timeout_s: deadline for the whole call, waiting for the server included [s]
    :param resend: send the request again when an answer does not come (module docstring);
        False waits for the one answer until the deadline
    :param settled: called before each resend; a response (not None) ends the call with it
    """
    client = node.create_client(srv_type, name)
    try:
        end = time.monotonic() + timeout_s
        while not client.service_is_ready():
            if time.monotonic() > end:
                return None
            spin(0.05)
        wait = FIRST_ATTEMPT_WAIT_S if resend else timeout_s
        while True:
            future = client.call_async(request)
            attempt_end = min(time.monotonic() + wait, end)
            while not future.done() and time.monotonic() < attempt_end:
                spin(0.05)
            if future.done():
                return future.result()
            client.remove_pending_request(future)
            if time.monotonic() >= end:
                return None
            if settled is not None:
                done = settled()
                if done is not None:
                    return done
            wait = min(2.0 * wait, MAX_ATTEMPT_WAIT_S)
    finally:
        node.destroy_client(client)


__all__ = ['FIRST_ATTEMPT_WAIT_S', 'MAX_ATTEMPT_WAIT_S', 'call_service']
