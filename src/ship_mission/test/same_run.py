"""The one comparison of a fleet's run with run_batch's (imported by the fleet tests)."""

import numpy as np

from ship_mission.time_series import COLUMNS


def assert_same_run(got, want, checks=True):
    """
    Assert two TimeSeries are the same run: length, end, every column to 1e-9.

    With ``checks``, also the reason and its kind, the heading loops and the current estimate.
    """
    assert (len(got), got.complete, got.end_time) == (len(want), want.complete, want.end_time)
    for c in COLUMNS:
        np.testing.assert_allclose(got[c], want[c], rtol=0.0, atol=1e-9, err_msg=c)
    if checks:
        assert (got.reason, got.reason_kind) == (want.reason, want.reason_kind)
        assert got.meta['heading_loops'] == want.meta['heading_loops']
        np.testing.assert_allclose(got.meta['current_estimate_ned'],
                                   want.meta['current_estimate_ned'], rtol=0.0, atol=1e-12)
