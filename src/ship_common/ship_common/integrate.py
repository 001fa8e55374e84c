"""
The one fixed-step RK4 of the suite (plant and reference filter).

States are sequences (tuples or lists) of components, each a float or a numpy array (one
element per run), or one numpy array holding the whole state (a row per component): the same
step integrates one ship or a batch of ships. A sequence comes back as a list.
"""

from typing import Any, Callable

import numpy as np

State = Any


def rk4_step(f: Callable[[State], State], y: State, h: float) -> State:
    """
    Advance y' = f(y) by one classical Runge-Kutta step of length h [s].

    :param f: right-hand side, state to derivative (autonomous: inputs held over the step)
    :param y: state components
    :param h: step length [s]
    :returns: the state after h
    """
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
