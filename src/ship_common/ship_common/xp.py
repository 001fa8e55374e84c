"""
The few maths operations the cores use, for one ship (floats) or many (numpy arrays).

A core written with arithmetic operators plus these functions serves one ship and a batch of
ships with the same code: :func:`ops` picks :data:`SCALAR` (``math``, fast on floats) or
:data:`ARRAY` (numpy, elementwise over runs) from its argument. Conditionals are written
branch-free with ``where`` (both branches are evaluated), logical and/or with ``&`` and ``|``
(Python bools support them too). ``stack`` makes one state out of components: a tuple of
floats, or one array with a row per component (so that RK4 adds whole states at once).
"""

import math
from typing import Any

import numpy as np

from ship_common.angles import wrap_to_pi


def _where(cond: bool, a: Any, b: Any) -> Any:
    return a if cond else b


def _clip(a: float, lo: float, hi: float) -> float:
    # min(max(a, lo), hi) with comparisons (two builtin calls cost more); NaN stays NaN.
    return lo if a < lo else (hi if a > hi else a)


def _clip_array(a: Any, lo: Any, hi: Any) -> Any:
    return np.minimum(np.maximum(a, lo), hi)


class Ops:
    """A namespace of elementwise operations (one instance for floats, one for arrays)."""

    def __init__(self, name: str, **fns: Any) -> None:
        self.name = name
        self.__dict__.update(fns)

    def __repr__(self) -> str:
        """Name the namespace."""
        return 'Ops(%s)' % self.name


_NAMES = ('sqrt', 'sin', 'cos', 'tanh', 'atan', 'atan2', 'exp', 'log', 'hypot', 'copysign')

#: Operations on Python floats (``math``; ``where`` is a plain conditional expression).
SCALAR = Ops('scalar', abs=abs, where=_where, clip=_clip, minimum=min, maximum=max, stack=tuple,
             wrap_to_pi=wrap_to_pi, isnan=math.isnan,
             nan_to_num=lambda v: 0.0 if math.isnan(v) else v,
             **{n: getattr(math, n) for n in _NAMES})

#: Elementwise operations on numpy arrays (one element per run).
ARRAY = Ops('array', abs=np.abs, where=np.where, clip=_clip_array, minimum=np.minimum,
            stack=np.array,
            maximum=np.maximum, wrap_to_pi=wrap_to_pi, isnan=np.isnan, nan_to_num=np.nan_to_num,
            **{n: getattr(np, {'atan': 'arctan', 'atan2': 'arctan2'}.get(n, n))
               for n in _NAMES})


def ops(value: Any) -> Ops:
    """Return :data:`ARRAY` if ``value`` is a numpy array, else :data:`SCALAR`."""
    return ARRAY if isinstance(value, np.ndarray) else SCALAR
