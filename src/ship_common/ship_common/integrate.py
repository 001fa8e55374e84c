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
    # Lists, not tuple(generator): a list comprehension is the cheaper loop in CPython.
    hh, h6 = 0.5 * h, h / 6.0
    k1 = f(y)
    k2 = f([a + hh * b for a, b in zip(y, k1)])
    k3 = f([a + hh * b for a, b in zip(y, k2)])
    k4 = f([a + h * b for a, b in zip(y, k3)])
    return [a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
            for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]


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
