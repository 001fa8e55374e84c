"""
An example guidance law from outside the suite: LOS with a lookahead that grows with speed.

Registered in this package's ``pyproject.toml`` under the entry-point group
``vf_guidance.laws``; once the package is installed, ``guidance_law: speed_los`` runs it in
the node, ``compare_laws``, ``convergence`` and campaigns. The law::

    Delta(U) = max(LOOKAHEAD_TIME U, MIN_FRACTION delta)
    chi_d    = gamma_p - atan(y_e / Delta(U)),   beta = beta_c

with U the measured speed over ground (``inputs.U``) and ``delta`` the guidance's own
lookahead parameter. A constant lookahead time keeps the time to reach the lookahead point
the same at every speed (Fossen 2011, Handbook of Marine Craft Hydrodynamics and Motion
Control, sec. 10.3.2, "time-varying lookahead distance"); LOOKAHEAD_TIME is the paper's
Delta = 6.5 m at U = 0.41 m/s, so at the paper's speed this is the built-in ``los``.

Written with :func:`ship_common.xp.ops` of its inputs, it runs on one ship (floats), on the
numpy fleet (arrays) and in the compiled fleet (JAX tracers) alike.

``plugin_los`` (also registered here) is the built-in LOS law under another name: the same
object, so ``compare_laws --laws los plugin_los`` gives the same numbers for both.
"""

from ship_common.xp import ops
from vf_guidance.guidance import LawInputs, LawResult

#: Lookahead time [s]: the paper's Delta = 6.5 m at its speed of 0.41 m/s.
LOOKAHEAD_TIME = 6.5 / 0.41
#: The lookahead never falls below this share of ``delta`` (a ship at rest still steers).
MIN_FRACTION = 0.5


def law_speed_los(inputs: LawInputs) -> LawResult:
    """LOS with Delta(U) = max(LOOKAHEAD_TIME U, MIN_FRACTION delta) (Fossen 2011, 10.3.2)."""
    xp = ops(inputs.y_e)
    delta = xp.maximum(LOOKAHEAD_TIME * inputs.U, MIN_FRACTION * inputs.params.delta)
    return LawResult(inputs.gamma_p - xp.atan(inputs.y_e / delta), inputs.beta_c,
                     1.0 + 0.0 * inputs.y_e, inputs.state)


__all__ = ['LOOKAHEAD_TIME', 'MIN_FRACTION', 'law_speed_los']
