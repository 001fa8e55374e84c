"""live_view: a client that joins late gets the latched topics (in-process, a free port)."""

import asyncio
import json
import struct
import time

from nav_msgs.msg import Path
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from std_msgs.msg import Bool

from ship_bringup.live_view import LiveView
from ship_ros.node_support import LATCHED
from ship_ros.ros_conversions import fill_path
from ship_testing.node_harness import RosHarness

HANG = 60.0


async def _late_client(port, topics):
    """Connect, subscribe to ``topics``; return ({topic: [payloads]}, {topic: channel})."""
    import websockets
    deadline = time.monotonic() + HANG
    got = {t: [] for t in topics}
    async with websockets.connect('ws://127.0.0.1:%d' % port, max_size=None,
                                  subprotocols=['foxglove.sdk.v1']) as ws:
        channels, by_sub = {}, {}
        while not all(got.values()):
            raw = await asyncio.wait_for(ws.recv(), timeout=deadline - time.monotonic())
            if isinstance(raw, str):
                msg = json.loads(raw)
                if msg.get('op') == 'advertise':
                    channels.update({ch['topic']: ch for ch in msg['channels']})
                    new = [t for t in topics if t in channels and t not in by_sub.values()]
                    subs = [{'id': len(by_sub) + i + 1, 'channelId': channels[t]['id']}
                            for i, t in enumerate(new)]
                    by_sub.update({s['id']: t for s, t in zip(subs, new)})
                    if subs:
                        await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
            elif raw[0] == 1:                                   # message data
                sub, log_ns = struct.unpack_from('<IQ', raw, 1)
                got[by_sub[sub]].append((log_ns, bytes(raw[13:])))
        return got, channels


def test_a_client_that_joins_late_gets_the_latched_path_and_verdict():
    with RosHarness(lambda **kw: LiveView('paper_straight', **kw),
                    [Parameter('port', value=0)]) as h:
        path = fill_path(Path(), [(0.0, 0.0), (100.0, 0.0)], 'map', 0)
        pub_path = h.publisher(Path, '/path', LATCHED)
        pub_done = h.publisher(Bool, '/mission_complete', LATCHED)
        assert h.wait_matched(pub_path) and h.wait_matched(pub_done)
        pub_path.publish(path)
        pub_done.publish(Bool(data=True))
        # Evidence that the view has both before any client exists.
        assert h.spin_until(lambda: {'/path', '/mission_complete'} <= set(h.node.latest), HANG)
        got, channels = asyncio.run(_late_client(
            h.node.server.port, ['/path', '/mission_complete', '/scene']))
    # The same messages (compared decoded: CDR padding bytes on the wire are not defined).
    assert deserialize_message(got['/path'][0][1], Path) == path
    assert deserialize_message(got['/mission_complete'][0][1], Bool) == Bool(data=True)
    assert channels['/path']['metadata'] == {'durability': 'transient_local'}
    assert channels['/odom']['metadata'] == {'durability': 'volatile'}
    assert got['/scene']        # the path and the waypoints of the static scene
