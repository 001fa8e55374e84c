"""
The one fixed-step RK4 of the suite (plant and reference filter).

States are sequences (tuples or lists) of components, each a float or a numpy array (one
element per run), or one numpy array holding the whole state (a row per component): the same
step integrates one ship or a batch of ships. A sequence comes back as a list.
"""

from typing import Any, Callable

import numpy as np

from ship_common.xp import ops, Ops

State = Any

#: RK4's stage offsets c_i (the stage is evaluated at y + c_i h k_{i-1}) and weights b_i * 6.
_STAGES = ((0.0, 1.0), (0.5, 2.0), (0.5, 2.0), (1.0, 1.0))


def rk4_step(f: Callable[[State], State], y: State, h: float, xp: Ops | None = None) -> State:
    """
    Advance y' = f(y) by one classical Runge-Kutta step of length h [s].

    :param f: right-hand side, state to derivative (autonomous: inputs held over the step)
    :param y: state components
    :param h: step length [s]
    :param xp: the op namespace of ``y`` when the caller has it (:func:`ship_common.xp.ops`)
    :returns: the state after h
    """
    xp = xp or ops(y)
    if xp.traced:     # JAX (compiled fleet): the four stages as one loop, the same sums
        return _rk4_traced(f, y, h, xp)
    if isinstance(y, np.ndarray):     # one array for the whole state: the same sums
        k1 = f(y)
        k2 = f(y + 0.5 * h * k1)
        k3 = f(y + 0.5 * h * k2)
        k4 = f(y + h * k3)
        return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return sequence_rk4(len(y))(f, y, h)


def sequence_rk4(n: int) -> Callable[[Callable[[State], State], State, float], list]:
    """
    Return :func:`rk4_step`'s sequence form for n components: ``step(f, y, h)``.

    For a caller that steps floats many times (the plant, the reference filter): the same
    step without the dispatch on the type of ``y`` at each call.
    """
    return _UNROLLED.get(n) or _unrolled(n)


#: :func:`rk4_step`'s sequence form written out for a number of components, by that number.
_UNROLLED: dict[int, Callable[[Callable[[State], State], State, float], list]] = {}

#: The sequence form of the step for components y0..y{n-1}: stage i adds its c_i h times
#: the previous stage's slope (the same sums as the array form, in the same order).
_UNROLLED_SOURCE = """
def step(f, y, h):
    hh, h6 = 0.5 * h, h / 6.0
    {y}, = y
    {k1}, = f(y)
    {k2}, = f(({s2},))
    {k3}, = f(({s3},))
    {k4}, = f(({s4},))
    return [{out}]
"""


def _unrolled(n: int) -> Callable[[Callable[[State], State], State, float], list]:
    """
    Make :func:`rk4_step`'s sequence form for n components (stored in :data:`_UNROLLED`).

    The step is written out component by component (one Python expression per sum, no loop
    or list comprehension per stage: on floats the loops cost more than the sums), from the
    one template :data:`_UNROLLED_SOURCE`; the stages take tuples, the step returns a list.
    """
    def names(p: str) -> list[str]:
        return ['%s%d' % (p, i) for i in range(n)]

    y, k1, k2, k3, k4 = (names(p) for p in ('y', 'a', 'b', 'c', 'd'))
    src = _UNROLLED_SOURCE.format(
        y=', '.join(y), k1=', '.join(k1), k2=', '.join(k2), k3=', '.join(k3),
        k4=', '.join(k4),
        s2=', '.join('%s + hh * %s' % v for v in zip(y, k1)),
        s3=', '.join('%s + hh * %s' % v for v in zip(y, k2)),
        s4=', '.join('%s + h * %s' % v for v in zip(y, k3)),
        out=', '.join('%s + h6 * (%s + 2.0 * %s + 2.0 * %s + %s)' % v
                      for v in zip(y, k1, k2, k3, k4)))
    namespace: dict[str, Any] = {}
    exec(compile(src, '<rk4_step, %d components>' % n, 'exec'), namespace)  # noqa: S102
    _UNROLLED[n] = namespace['step']
    return namespace['step']


def _rk4_traced(f: Callable[[State], State], y: State, h: float, xp: Ops) -> State:
    """
    :func:`rk4_step` on one traced array: the stages as a loop (``xp.scan``), so f is traced once.

    Stage i evaluates k_i = f(y + (c_i h) k_{i-1}) and adds b_i k_i to the sum, in the order of
    the unrolled step (0 + 1.0 k1 = k1 exactly, c_1 = 0 gives y + 0 = y), so the sums are the
    same floating-point operations.
    """
    def stage(carry: tuple, cw: Any) -> tuple:
        acc, k = carry
        k = f(y + cw[0] * h * k)
        return (acc + cw[1] * k, k), None

    zero = 0.0 * y
    acc = xp.scan(stage, (zero, zero), xp.asarray(_STAGES))[0][0]
    return y + h / 6.0 * acc
