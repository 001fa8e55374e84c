"""
A mission's time series as the messages the suite's nodes publish (for bags made without ROS).

:func:`series_messages` turns an in-process run (:func:`ship_mission.closed_loop.run_batch`) into
the suite's topics, step by step in the order the nodes publish them: the latched /path and
/mission_complete (false) first, then per control step /clock (with every state, as the sim
does with ``clock_publish_period`` 0), /odom, /rudder_angle,
/shaft_speed, /path_reference, /cross_track_error, /heading_ref, /rudder_cmd, and
/mission_complete (true) after the state that completed the mission. The bench writes them
with our writer; the tests write them with another (rosbags) to check the reader.
"""

from typing import Any, Iterator

from ship_common.registry import topic as topic_spec
from ship_ros.ros_conversions import (fill_clock, fill_odometry, fill_path_reference,
                                      heading_to_topic)
from ship_common.timeutil import seconds_to_ns
from ship_mission.suite_config import SuiteConfig
from ship_mission.time_series import TimeSeries
from waypoint_manager.path import make_path, PathState

#: the topics :func:`series_messages` yields, latched first, then in publishing order per step
TOPICS = ('/path', '/mission_complete', '/clock', '/odom', '/rudder_angle', '/shaft_speed',
          '/path_reference', '/cross_track_error', '/heading_ref', '/rudder_cmd')
#: topic -> type, from ship_common.registry
TOPIC_TYPES = {t: topic_spec(t).type_name for t in TOPICS}
#: the Float64 topics and their columns (registry), in publishing order within a step
FLOAT_COLUMNS = tuple((t, topic_spec(t).column) for t in TOPICS if topic_spec(t).column)


def series_messages(ts: TimeSeries, cfg: SuiteConfig, path_sample_step: float = 0.5
                    ) -> Iterator[tuple[int, str, Any]]:
    """
    Yield (step index, topic, message) for the whole run; index -1 before the first step.

    Columns are NED (:data:`ship_mission.time_series.COLUMNS`); the messages ENU as on the topics.
    /odom carries what the sensors delivered (the ``*_m`` columns, where the series has them),
    as the sim publishes it; the true motion of a run with sensors or waves is not written
    (no /ground_truth), so a bag made from such a run has no truth to give back.
    """
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry, Path
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Bool, Float64

    path = make_path(cfg.waypoints)
    pts = path.sample(path_sample_step)
    msg = Path()
    msg.header.frame_id = 'map'
    st = PathState()
    for n, e in pts:
        ref, st = path.query(float(n), float(e), st)
        msg.poses.append(fill_path_reference(PoseStamped(), 0, float(n), float(e), ref.gamma_p))
    yield -1, '/path', msg
    yield -1, '/mission_complete', Bool(data=False)
    d = dict(ts.data)
    for measured, key in (('x_m', 'x'), ('y_m', 'y'), ('psi_m', 'psi'), ('u_m', 'u'),
                          ('v_m', 'v'), ('r_m', 'r')):
        if measured in d:
            d[key] = d[measured]
    st = PathState()
    done = False
    for i in range(len(ts)):
        ns = seconds_to_ns(float(d['t'][i]))
        yield i, '/clock', fill_clock(Clock(), ns)
        yield i, '/odom', fill_odometry(Odometry(), ns, float(d['x'][i]), float(d['y'][i]),
                                        float(d['psi'][i]), float(d['u'][i]),
                                        float(d['v'][i]), float(d['r'][i]))
        ref, st = path.query(float(d['x'][i]), float(d['y'][i]), st)
        for topic, col in FLOAT_COLUMNS:
            if topic == '/cross_track_error':
                yield i, '/path_reference', fill_path_reference(PoseStamped(), ns, ref.x_p,
                                                                ref.y_p, ref.gamma_p)
            value = heading_to_topic(d[col][i]) if col == 'psi_d' else d[col][i]
            yield i, topic, Float64(data=float(value))
        if ref.complete and not done:
            yield i, '/mission_complete', Bool(data=True)
            done = True
