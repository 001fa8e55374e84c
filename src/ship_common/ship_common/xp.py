"""
The few maths operations the cores use, for one ship (floats) or many (numpy arrays).

A core written with arithmetic operators plus these functions serves one ship and a batch of
ships with the same code: :func:`ops` picks :data:`SCALAR` (``math``, fast on floats) or
:data:`ARRAY` (numpy, elementwise over runs) from its argument. Conditionals are written
branch-free with ``where`` (both branches are evaluated), logical and/or with ``&`` and ``|``
(Python bools support them too). ``stack`` makes one state out of components: a tuple of
floats, or one array with a row per component (so that RK4 adds whole states at once).

A third namespace, for JAX arrays and tracers (the compiled fleet,
:mod:`ship_mission.compiled_fleet`), is registered with :func:`register` by the package that
imports JAX: this package never imports it, so no vessel needs JAX. Its ``traced`` is True:
the cores then take the branch-free form of the few steps that branch on a value (a loop
bound, a step length). ``take`` indexes a constant table by a per-run index and
``while_loop`` runs ``body`` while ``cond`` holds (a Python loop, or ``lax.while_loop``).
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


def _take(table: Any, index: Any) -> Any:
    return table[index]


def _while_loop(cond: Any, body: Any, state: Any) -> Any:
    while cond(state):
        state = body(state)
    return state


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
SCALAR = Ops('scalar', traced=False, take=_take, while_loop=_while_loop, abs=abs,
             where=_where, clip=_clip, minimum=min, maximum=max, stack=tuple,
             wrap_to_pi=wrap_to_pi, isnan=math.isnan,
             nan_to_num=lambda v: 0.0 if math.isnan(v) else v,
             **{n: getattr(math, n) for n in _NAMES})

#: Elementwise operations on numpy arrays (one element per run).
ARRAY = Ops('array', traced=False, take=_take, while_loop=_while_loop,
            searchsorted=np.searchsorted, argmin=np.argmin, abs=np.abs, where=np.where,
            clip=_clip_array, minimum=np.minimum, stack=np.array,
            maximum=np.maximum, wrap_to_pi=wrap_to_pi, isnan=np.isnan, nan_to_num=np.nan_to_num,
            **{n: getattr(np, {'atan': 'arctan', 'atan2': 'arctan2'}.get(n, n))
               for n in _NAMES})


#: Makes a named tuple from a tuple of all its fields without the Python ``__new__`` frame of
#: its class (about half the cost, in the cores' per-step code):
#: ``new_tuple(ShipState, (u_r, v_r, ...))``. It checks nothing: only where every field is
#: passed, in order.
new_tuple = tuple.__new__


#: The registered namespace of a third array type (JAX), and that type; see :func:`register`.
_EXTRA: list[Any] = [None, ()]


def register(namespace: Ops, types: tuple[type, ...]) -> None:
    """Make :func:`ops` return ``namespace`` for values of ``types`` (e.g. JAX arrays)."""
    _EXTRA[:] = [namespace, types]


def ops(value: Any) -> Ops:
    """Return :data:`ARRAY` for a numpy array, the registered namespace of its type, or SCALAR."""
    if type(value) is float:      # the one ship's case first (no isinstance checks)
        return SCALAR
    if isinstance(value, np.ndarray):
        return ARRAY
    if _EXTRA[0] is not None and isinstance(value, _EXTRA[1]):
        return _EXTRA[0]
    return SCALAR
