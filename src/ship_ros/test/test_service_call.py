"""call_service: an answer that is lost is asked for again; a deadline ends the wait."""

import itertools

from std_srvs.srv import Trigger

from ship_ros.service_call import call_service


class FakeFuture:
    """A future that an answer makes done."""

    def __init__(self) -> None:
        self.value = None

    def done(self) -> bool:
        return self.value is not None

    def result(self):
        return self.value


class FakeClient:
    """A client whose first ``lose`` answers are lost, and the rest arrive at once."""

    def __init__(self, lose: int, ready: bool = True) -> None:
        self.lose, self.ready, self.sent, self.removed = lose, ready, 0, 0

    def service_is_ready(self) -> bool:
        return self.ready

    def call_async(self, request):
        self.sent += 1
        fut = FakeFuture()
        if self.sent > self.lose:
            fut.value = Trigger.Response(success=True, message='answer %d' % self.sent)
        return fut

    def remove_pending_request(self, future) -> None:
        self.removed += 1


class FakeNode:
    def __init__(self, client: FakeClient) -> None:
        self.client, self.destroyed = client, 0

    def create_client(self, srv_type, name):
        return self.client

    def destroy_client(self, client) -> None:
        self.destroyed += 1


class FakeClock:
    """monotonic() advanced by the spins only: the test runs in no time and is exact."""

    def __init__(self) -> None:
        self.now = 0.0

    def spin(self, seconds: float) -> None:
        self.now += seconds


def run(monkeypatch, client, timeout, **kw):
    clock = FakeClock()
    monkeypatch.setattr('ship_ros.service_call.time.monotonic', lambda: clock.now)
    node = FakeNode(client)
    res = call_service(node, clock.spin, Trigger, 'x', Trigger.Request(), timeout, **kw)
    assert node.destroyed == 1
    return res, clock.now


def test_a_lost_answer_is_asked_for_again(monkeypatch):
    client = FakeClient(lose=2)
    res, t = run(monkeypatch, client, 30.0)
    assert res.message == 'answer 3'
    assert client.sent == 3 and client.removed == 2
    assert 3.0 <= t < 3.2        # waited 1 s, then 2 s, before the third request


def test_without_resend_one_request_waits_to_the_deadline(monkeypatch):
    client = FakeClient(lose=1)
    res, t = run(monkeypatch, client, 10.0, resend=False)
    assert res is None and client.sent == 1 and t >= 10.0


def test_settled_ends_the_call_before_a_resend(monkeypatch):
    client = FakeClient(lose=5)
    calls = itertools.count(1)
    res, _ = run(monkeypatch, client, 30.0,
                 settled=lambda: Trigger.Response(message='settled') if next(calls) == 2
                 else None)
    assert res.message == 'settled' and client.sent == 2


def test_no_server_gives_none_at_the_deadline(monkeypatch):
    client = FakeClient(lose=0, ready=False)
    res, t = run(monkeypatch, client, 2.0)
    assert res is None and client.sent == 0 and t > 2.0
