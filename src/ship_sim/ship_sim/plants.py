"""The plant of a :class:`~ship_sim.esso_osaka.ShipParams`, picked by its ``model_variant``."""

from typing import Any

from ship_sim.esso_osaka import EssoOsaka, ShipParams
from ship_sim.mmg import ESSO_OSAKA_HULL, MmgHull, MmgShip


def hull_for(p: ShipParams) -> MmgHull:
    """Return the MMG hull of ``p``: its ship file's, or the Esso Osaka without one."""
    if not p.ship:
        return ESSO_OSAKA_HULL
    from ship_sim.ship_file import hull_of, load_ship   # the YAML reader only when named
    return hull_of(load_ship(p.ship))


def make_plant(p: ShipParams, u_equilibrium: float,
               current: tuple[Any, Any] | None = None) -> EssoOsaka:
    """
    Return the plant of ``p``: :class:`MmgShip` for ``mmg``, else :class:`EssoOsaka`.

    :param u_equilibrium: straight-ahead speed of the Abkowitz variants' rudder inflow c0 [m/s]
    :param current: (V_c [m/s], beta_c [rad]) in place of the parameters' current, floats or
        arrays with one element per run
    """
    if p.model_variant == 'mmg':
        return MmgShip(p, u_equilibrium, current=current, hull=hull_for(p))
    return EssoOsaka(p, u_equilibrium, current=current)
