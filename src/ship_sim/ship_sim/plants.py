"""The plant of a :class:`~ship_sim.esso_osaka.ShipParams`, picked by its ``model_variant``."""

from typing import Any

from ship_sim.esso_osaka import EssoOsaka, ShipParams
from ship_sim.mmg import MmgEssoOsaka


def make_plant(p: ShipParams, u_equilibrium: float,
               current: tuple[Any, Any] | None = None) -> EssoOsaka:
    """
    Return the plant of ``p``: :class:`MmgEssoOsaka` for ``mmg``, else :class:`EssoOsaka`.

    :param u_equilibrium: straight-ahead speed of the Abkowitz variants' rudder inflow c0 [m/s]
    :param current: (V_c [m/s], beta_c [rad]) in place of the parameters' current, floats or
        arrays with one element per run
    """
    cls = MmgEssoOsaka if p.model_variant == 'mmg' else EssoOsaka
    return cls(p, u_equilibrium, current=current)
