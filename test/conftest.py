"""
System tests on several pytest-xdist workers (scripts/test.sh: ``-n``, ``--dist loadgroup``).

A module-scoped fixture (a mission run once for a module's tests) must run once, so every
test that uses one of its module's shared fixtures is put in an xdist group named after the
module: xdist sends a group to one worker. The other tests go to whichever worker is free,
the longest first (:data:`LONGEST_FIRST`): xdist hands out the groups (the largest first) and
then the other tests in collection order, each to the next worker with almost nothing left, so
a long test collected last ran alone at the end (measured: one worker 276 s, the other two
147 s and 142 s). Without xdist the marks and the order change nothing but the order.
"""

import pytest

#: Tests that take long (wall time measured under test.sh's load, in seconds), the longest
#: first: collected before the others so that they start first. Only the order: a name here
#: that no longer exists orders nothing.
LONGEST_FIRST = (
    'test_ros_integration.py::test_the_daily_ros2_verbs_against_live_nodes',            # 78
    'test_mmg_system.py::test_the_mmg_plant_runs_through_the_suite_as_in_process',      # 27
    'test_realtime_system.py::test_whole_suite_in_realtime_at_10x_to_completion',       # 26
    'test_ros_integration.py::test_a_protocol_client_receives_odom_from_live_view',     # 20
    'test_ros_integration.py::test_lifecycle_set_deactivates_the_autopilot',            # 16
    'test_ros_integration.py::test_a_best_effort_odometry_source_drives_a_mission',     # 16
    'test_docs.py::test_the_generated_tables_equal_what_the_code_makes',                # 10
    'test_style.py::test_flake8',                                                       # 10
    'test_realtime_system.py::test_run_mission_stops_an_infeasible_mission_promptly',   # 9
    'test_system.py::test_a_bag_whose_recorder_was_killed_still_opens',                 # 8
    'test_system.py::test_killing_a_node_stops_the_mission_and_leaves_no_process',      # 7
    'test_run_mission_guards.py::test_integers_reach_the_nodes_as_floats',              # 7
    'test_run_mission_guards.py::test_a_second_clock_publisher_stops_the_mission',      # 6
)


def _rank(item: pytest.Item) -> int:
    """Place of a test in :data:`LONGEST_FIRST` (after every listed one if not listed)."""
    nodeid = item.nodeid.split('/')[-1]
    for i, prefix in enumerate(LONGEST_FIRST):
        if nodeid.startswith(prefix):
            return i
    return len(LONGEST_FIRST)


@pytest.hookimpl(tryfirst=True)     # before xdist reads the marks (it names the groups)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Group the tests that share a module-scoped fixture (module docstring)."""
    for item in items:
        info = getattr(item, '_fixtureinfo', None)
        module = getattr(item, 'module', None)
        if info is None or module is None:
            continue
        # The module's own fixtures (tmp_path_factory and other built-ins are session-scoped
        # and hold nothing to share).
        shared = [name for name, defs in info.name2fixturedefs.items()
                  if any(d.scope != 'function'
                         and getattr(d.func, '__module__', '') == module.__name__
                         for d in defs)]
        if shared:
            item.add_marker(pytest.mark.xdist_group(name=module.__name__))
    # A stable sort: the grouped tests keep their order (xdist sends each group whole).
    items.sort(key=_rank)
