"""
Statistics over seeded runs: mean with a 95 % interval, and paired differences between laws.

Every law runs on the same seeds (the same sensor noise and waves: :mod:`ship_sim.sensors`
draws a fixed number of random numbers per sample), so two laws are compared seed by seed:
the paired t-test on the per-seed differences (Student 1908; ``scipy.stats.ttest_rel``), whose
95 % interval is mean(d) +- t_{0.975, n-1} s_d / sqrt(n). Over the pairs of laws of one KPI
the p-values are corrected for multiple comparisons with Holm's step-down method (Holm 1979),
so that "significant" keeps a family-wise error rate of 5 % per KPI and scenario.

A KPI that a run does not have (no completion, never within the approach band) is left out of
that run's mean and of the pairs that need it; the counts say how many seeds remain. With
fewer than two values there is no interval (None), never a made-up one. Differences that are
the same on every seed (a scenario without randomness) have no spread: they are reported as
deterministic, not given a p-value.
"""

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy import stats

#: Confidence level of the intervals and significance level of the tests.
LEVEL = 0.95


@dataclass(frozen=True)
class Interval:
    """Mean of n values with its 95 % t interval (None for n < 2)."""

    n: int
    mean: float | None
    lo: float | None
    hi: float | None
    std: float | None


def interval(values: Sequence[float | None]) -> Interval:
    """Return the mean and 95 % t interval of the finite ``values`` (None ones left out)."""
    a = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    n = len(a)
    if n == 0:
        return Interval(0, None, None, None, None)
    mean = float(np.mean(a))
    if n < 2:
        return Interval(1, mean, None, None, None)
    sd = float(np.std(a, ddof=1))
    half = float(stats.t.ppf(0.5 + LEVEL / 2.0, n - 1)) * sd / math.sqrt(n)
    return Interval(n, mean, mean - half, mean + half, sd)


@dataclass(frozen=True)
class Paired:
    """The paired difference a - b over the seeds both have, and its test."""

    a: str
    b: str
    diff: Interval          #: of a - b, per seed
    p: float | None         #: two-sided paired t-test (None: fewer than 2 pairs, no spread)
    p_holm: float | None = None
    deterministic: bool = False   #: the same difference on every seed (no spread)

    @property
    def significant(self) -> bool:
        """True when the Holm-corrected p is below 1 - LEVEL, or a nonzero constant."""
        if self.deterministic:
            return self.diff.mean is not None and self.diff.mean != 0.0
        return self.p_holm is not None and self.p_holm < 1.0 - LEVEL


def paired(a_name: str, a: Sequence[float | None], b_name: str, b: Sequence[float | None]
           ) -> Paired:
    """Compare two laws' values seed by seed (the same index is the same seed)."""
    d = [x - y for x, y in zip(a, b)
         if x is not None and y is not None and math.isfinite(x) and math.isfinite(y)]
    iv = interval(d)
    if iv.n < 2:
        return Paired(a_name, b_name, iv, None)
    if iv.std == 0.0:
        return Paired(a_name, b_name, iv, None, deterministic=True)
    p = float(stats.ttest_1samp(np.array(d), 0.0).pvalue)   # = ttest_rel on the pairs
    return Paired(a_name, b_name, iv, p)


def holm(tests: list[Paired]) -> list[Paired]:
    """Return ``tests`` with Holm's step-down corrected p-values (in the same order)."""
    idx = [i for i, t in enumerate(tests) if t.p is not None]
    m = len(idx)
    order = sorted(idx, key=lambda i: tests[i].p)
    out = list(tests)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * tests[i].p))
        t = tests[i]
        out[i] = Paired(t.a, t.b, t.diff, t.p, running, t.deterministic)
    return out


def pairwise(values: dict[str, Sequence[float | None]]) -> list[Paired]:
    """Every pair of laws (in the given order) on one KPI, Holm-corrected."""
    names = list(values)
    tests = [paired(a, values[a], b, values[b])
             for i, a in enumerate(names) for b in names[i + 1:]]
    return holm(tests)
