"""
Nomoto first-order identification from a simulated zig-zag (how the autopilot's K, T are set).

No published K, T exist for the Esso Osaka; the autopilot's defaults come from
:func:`identify_nomoto`: a 10/10 zig-zag at the scenario speed, with the surge governor on, and
a least-squares fit of T r_dot + r = K delta + b_0 (paper eq. 20) on the recorded yaw rate.
Signs are the suite's (positive rudder turns to starboard, r clockwise).
"""

import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ship_sim.esso_osaka import advance, GovernorState, initial_state, ShipParams
from ship_sim.plants import make_plant


class NomotoFit(NamedTuple):
    """Identified Nomoto model."""

    K: float    #: gain [1/s]
    T: float    #: time constant [s]
    b0: float   #: bias [rad/s]
    rms: float  #: rms of the fit residual on r_dot [rad/s^2]


def zigzag(params: ShipParams, amplitude_deg: float = 10.0, duration: float = 400.0,
           dt: float = 0.1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run a zig-zag: rudder +-A, switched when the heading passes +-A from the start."""
    p = replace(params, current_speed=0.0, psi0_deg=0.0, u0=params.desired_speed)
    plant = make_plant(p, p.u0)
    x = initial_state(p)
    gov = GovernorState()
    amp = math.radians(amplitude_deg)
    cmd = amp
    ts, rs, ds = [], [], []
    for k in range(int(round(duration / dt))):
        if cmd > 0 and x.psi >= amp:
            cmd = -amp
        elif cmd < 0 and x.psi <= -amp:
            cmd = amp
        ts.append(k * dt)
        rs.append(x.r)
        ds.append(x.delta)
        x, gov, _ = advance(plant, x, gov, cmd, dt)
    return np.array(ts), np.array(rs), np.array(ds)


def identify_nomoto(params: ShipParams, amplitude_deg: float = 10.0,
                    duration: float = 400.0) -> NomotoFit:
    """Least-squares fit of eq. (20) to a zig-zag: r_dot = -r/T + (K/T) delta + b0/T."""
    t, r, d = zigzag(params, amplitude_deg, duration)
    dt = t[1] - t[0]
    rdot = np.gradient(r, dt)
    keep = t > 20.0
    A = np.column_stack([r[keep], d[keep], np.ones(keep.sum())])
    coef, *_ = np.linalg.lstsq(A, rdot[keep], rcond=None)
    T = -1.0 / coef[0]
    K = coef[1] * T
    b0 = coef[2] * T
    rms = float(np.sqrt(np.mean((A @ coef - rdot[keep]) ** 2)))
    return NomotoFit(float(K), float(T), float(b0), rms)


if __name__ == '__main__':
    for variant in ('literal', 'consistent', 'mmg'):
        fit = identify_nomoto(ShipParams(model_variant=variant))
        print('%s: K = %.4f 1/s, T = %.2f s, b0 = %.2e rad/s (rudder bias %.2f deg), rms %.2e'
              % (variant, fit.K, fit.T, fit.b0, math.degrees(-fit.b0 / fit.K), fit.rms))
