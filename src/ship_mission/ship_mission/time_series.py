"""
A mission's time series: the one table the in-process runner, the fleet and the bag reader make.

Analysis (metrics, plots, comparisons) takes this data type from here, not from the runner.
Why a mission ended is data: :attr:`TimeSeries.reason_kind` is one of :data:`REASON_KINDS`
and :attr:`TimeSeries.reason` the sentence for people (with the numbers).
"""

from dataclasses import dataclass, field

import numpy as np

# The outcome kinds (COMPLETED ... UNKNOWN, REASON_KINDS) have their home in ship_common.outcomes,
# which the FollowPath action shares; they are importable from here as before.
from ship_common.outcomes import (COMPLETED, DIVERGED, INFEASIBLE, OFF_PATH,  # noqa: F401
                                  REASON_KINDS, TIME_LIMIT, UNKNOWN)

#: Columns of a mission's time series (NED, SI units, radians; rudder positive to starboard).
#: x, y, psi, u, v, r are the true motion (with the waves' share, ship_sim.sensors); the *_m
#: columns are what the sensors delivered (/odom), y_e is the guidance's cross-track error of
#: the measured position (/cross_track_error) and y_e_true eq. (6) on the true position with
#: the same path reference (the metrics judge it). Without sensors or waves both are equal.
COLUMNS = ('t', 'x', 'y', 'psi', 'u', 'v', 'r', 'delta_c', 'delta', 'y_e', 'chi_d', 'psi_d',
           'beta', 'leg', 'theta', 'progress', 'u_r', 'n', 's', 'saturated',
           'x_m', 'y_m', 'psi_m', 'u_m', 'v_m', 'r_m', 'y_e_true')


@dataclass
class TimeSeries:
    """Time series of one mission, one numpy array per column, plus what ended it."""

    data: dict[str, np.ndarray]
    complete: bool
    end_time: float
    meta: dict = field(default_factory=dict)
    reason: str = ''   #: why the mission ended without completing ('' if it completed)
    #: why it ended, one of :data:`REASON_KINDS` ('' given: completed if complete, else unknown)
    reason_kind: str = ''

    def __post_init__(self) -> None:
        """Fill in the kind when only completion is known; refuse an unknown kind."""
        if not self.reason_kind:
            self.reason_kind = COMPLETED if self.complete else UNKNOWN
        if self.reason_kind not in REASON_KINDS:
            raise ValueError('TimeSeries: reason_kind %r is not one of %s'
                             % (self.reason_kind, ', '.join(REASON_KINDS)))
        if (self.reason_kind == COMPLETED) != bool(self.complete):
            raise ValueError('TimeSeries: reason_kind %r contradicts complete=%s'
                             % (self.reason_kind, self.complete))

    def __getitem__(self, key: str) -> np.ndarray:
        """Return column ``key``."""
        return self.data[key]

    def __len__(self) -> int:
        """Return the number of samples."""
        return len(self.data['t'])
