"""
Wind force and moment on the Esso Osaka: Blendermann's (1994) loaded-tanker coefficients.

Blendermann (1994, Parameter identification of wind loads on ships, J. Wind Eng. Ind.
Aerodyn. 51: 339-351; also Fossen 2021, Handbook of Marine Craft Hydrodynamics and Motion
Control, 2nd ed., section 10.1) fits the wind loads of 17 ship types with five numbers each;
for a loaded tanker CD_t = 0.70, CD_lAF = 0.90 (wind from ahead) and 0.55 (from astern),
delta = 0.40 (kappa = 3.1, for the heel moment, is not used). With gamma the apparent wind's
angle of attack (the direction it comes from, relative to the bow, positive from starboard)
and q = rho_a / 2 V_A^2 its dynamic pressure::

    CD_l = CD_lAF A_F / A_L
    den  = 1 - delta / 2 (1 - CD_l / CD_t) sin^2(2 gamma)
    X_W  = -q A_F CD_lAF cos(gamma) / den
    Y_W  = -q A_L CD_t sin(gamma) / den             (wind from starboard pushes to port)
    N_W  = Y_W L (s_L / L - 0.18 (|gamma| - pi/2))  (centre of effort moves aft with gamma)

The windage areas are those of the 3.0 m model of the free-running tests (FRT-DS-ESSO:
transverse A_T = 0.135 m^2, lateral A_L = 0.520 m^2), as fractions of L^2, so that they scale
with the plant's length (Froude similarity: a wind speed at the plant's scale gives forces in
the ratio of the plant's); the centroid of the lateral area is taken at midship (s_L = 0, a
simplification: the authors' simulator publishes Fujiwara's geometry for this model, LCW
-0.01299 m, config/ships/esso_osaka_mmg.yaml). The functions take floats or numpy arrays
(:mod:`ship_common.xp`).
"""

import math
from typing import Any

from ship_common.xp import ops, Ops

RHO_AIR = 1.225            # [kg/m^3]
CD_T = 0.70                # Blendermann (1994), tanker loaded
CD_LAF_AHEAD = 0.90
CD_LAF_ASTERN = 0.55
DELTA_W = 0.40
A_F_L2 = 0.135 / 3.0 ** 2  # frontal (transverse) projected area / L^2 (FRT-DS-ESSO model)
A_L_L2 = 0.520 / 3.0 ** 2  # lateral projected area / L^2
S_L_L = 0.0                # centroid of the lateral area forward of midship / L (assumed)


def wind_velocity_ned(speed: Any, from_rad: Any, xp: Ops | None = None) -> tuple[Any, Any]:
    """Return the wind's velocity (north, east) [m/s] for a wind from ``from_rad``."""
    xp = xp or ops(from_rad)
    return -speed * xp.cos(from_rad), -speed * xp.sin(from_rad)


def wind_force(u_g: Any, v_g: Any, psi: Any, wind_ned: tuple[Any, Any], L: float,
               xp: Ops | None = None) -> tuple[Any, Any, Any]:
    """
    Return the wind's X, Y [N] and N [N m] on the ship (body axes, midship).

    :param u_g: surge speed over ground [m/s]
    :param v_g: sway speed over ground [m/s], to starboard
    :param psi: heading [rad], clockwise from North
    :param wind_ned: the wind's velocity (north, east) [m/s]
    :param L: ship length [m]
    """
    xp = xp or ops(u_g)
    wn, we = wind_ned
    c, s = xp.cos(psi), xp.sin(psi)
    # Air velocity relative to the ship, body axes.
    ua = wn * c + we * s - u_g
    va = -wn * s + we * c - v_g
    gamma = xp.atan2(-va, -ua)          # where the apparent wind comes from, from the bow
    q = 0.5 * RHO_AIR * (ua * ua + va * va)
    a_f, a_l = A_F_L2 * L * L, A_L_L2 * L * L
    ahead = xp.abs(gamma) <= 0.5 * math.pi
    cd_laf = xp.where(ahead, CD_LAF_AHEAD, CD_LAF_ASTERN)
    s2 = xp.sin(2.0 * gamma)
    den = 1.0 - 0.5 * DELTA_W * (1.0 - cd_laf * a_f / (a_l * CD_T)) * s2 * s2
    X = -q * a_f * cd_laf * xp.cos(gamma) / den
    Y = -q * a_l * CD_T * xp.sin(gamma) / den
    N = Y * L * (S_L_L - 0.18 * (xp.abs(gamma) - 0.5 * math.pi))
    return X, Y, N
