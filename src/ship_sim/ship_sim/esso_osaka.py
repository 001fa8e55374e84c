"""
3-DOF (surge, sway, yaw) Esso Osaka model, Abkowitz (1980), Froude-scaled (default 1:100).

The equations, coefficients and the two variants are those of ``docs/plant.md``.
The state is the velocity relative to the water and the pose in NED::

    x = (u_r [m/s], v_r [m/s], r [rad/s], x_n [m], y_e [m], psi [rad], delta [rad])

with the body velocity in FRD (v starboard, r clockwise) and delta the actual rudder angle in
the suite's sign (positive turns to starboard); the hydrodynamics use the SNAME sign through
:func:`ship_common.frames.rudder_to_sname`. The inputs, held over a step, are the rudder
command delta_c [rad] and the shaft speed n [rev/s].

Plant as a function (python-control's ``updfcn``, Fossen's PythonVehicleSimulator): ``rhs`` is
pure, ``step`` integrates it with fixed-step RK4 at ``integration_step`` (finer than the
control period), and nothing is global.

One ship or many: every function takes floats or numpy arrays (one element per run, e.g. the
current of each run) through the op namespace of :mod:`ship_common.xp`; the variant is a
property of the plant object, so a batch shares it.
"""

import functools
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

from ship_common.angles import wrap_to_pi
from ship_common.frames import body_to_ned, current_body, rudder_to_sname
from ship_common.integrate import rk4_step, sequence_rk4
from ship_common.limits import RUDDER_STOP_RAD, saturate
from ship_common.params import param, validate_fields
from ship_common.xp import new_tuple, ops, Ops, SCALAR
from ship_sim.wind import wind_force, wind_velocity_ned

KNOT = 0.5144  # [m/s]


class ShipState(NamedTuple):
    """Plant state; velocities relative to the water, pose in NED, rudder in the suite's sign."""

    u_r: float    #: surge speed through the water [m/s]
    v_r: float    #: sway speed through the water [m/s], positive to starboard
    r: float      #: yaw rate [rad/s], positive clockwise (to starboard)
    x: float      #: north [m]
    y: float      #: east [m]
    psi: float    #: heading [rad], clockwise from North, wrapped
    delta: float  #: actual rudder angle [rad], positive turns to starboard


@dataclass(frozen=True)
class ShipParams:
    """Parameters of the simulated ship; defaults are the paper's scenario at 1:100."""

    model_variant: str = param('literal', 'Model variant (docs/plant.md): literal is the '
                               'course-stable source model, consistent is course-unstable, mmg '
                               'is the MMG model of the 3.0 m Esso Osaka (ship_sim.mmg)',
                               choices=('literal', 'consistent', 'mmg'))
    ship: str = param('', 'Ship file (config/ships/NAME.yaml, or a path) whose hull the mmg '
                      'plant integrates; empty: the built-in Esso Osaka (ship_sim.ship_file)')
    scale: float = param(100.0, 'Froude scale ratio of the model (full scale / model)', '1',
                         1.0, 1000.0)
    current_speed: float = param(0.0, 'Ocean current speed V_c', 'm/s', 0.0, 10.0)
    current_direction_deg: float = param(
        0.0, 'Direction the current flows toward, beta_c, clockwise from North', 'deg',
        -360.0, 360.0)
    wind_speed: float = param(0.0, 'True wind speed V_w at the plant scale (0: no wind force; '
                              'ship_sim.wind)', 'm/s', 0.0, 30.0)
    wind_direction_deg: float = param(
        0.0, 'Direction the wind comes from, clockwise from North', 'deg', -360.0, 360.0)
    rudder_limit: float = param(RUDDER_STOP_RAD, 'Rudder angle limit', 'rad', 0.0, 1.5,
                                low_open=True)
    rudder_rate_limit: float = param(math.radians(23.3), 'Rudder rate limit (2.33 deg/s full '
                                     'scale)', 'rad/s', 0.0, 100.0, low_open=True)
    rudder_time_constant: float = param(0.1, 'Rudder servo time constant', 's', 0.0, 100.0,
                                        low_open=True)
    integration_step: float = param(0.05, 'Internal RK4 step of the plant', 's', 0.0, 1.0,
                                    low_open=True)
    thrust_nn: float = param(0.0309e-5, "Propeller coefficient T'_nn", '1', 0.0, 1.0,
                             low_open=True)
    thrust_factor: float = param(
        1.0, 'Factor on the propeller thrust and slipstream loading of the Abkowitz variants '
        '(1: the source table; 0.39 balances the FRT-DS-ESSO straight runs, '
        'docs/plant_validation.md; no effect on mmg)', '1', 0.01, 10.0)
    mmg_crossflow_yaw_factor: float = param(
        1.0, "Factor on C_rY, the yaw-rate weighting of the mmg hull's sway cross-flow drag "
        '(1: Miyauchi et al. 2022 as published; 0.4 fits the FRT-DS-ESSO speed loss in '
        '35-deg turns, docs/plant_validation.md; no effect on literal, consistent)', '1',
        0.0, 5.0)
    # The initial state is used once, at start-up: read-only on the node.
    x0: float = param(0.0, 'Initial position north', 'm', -1e7, 1e7, read_only=True)
    y0: float = param(0.0, 'Initial position east', 'm', -1e7, 1e7, read_only=True)
    psi0_deg: float = param(26.0, 'Initial heading, clockwise from North', 'deg', -360.0, 360.0,
                            read_only=True)
    u0: float = param(0.41, 'Initial surge speed through the water', 'm/s', 0.0, 5.0,
                      read_only=True)
    desired_speed: float = param(0.41, 'Surge speed through the water held by the governor',
                                 'm/s', 0.0, 5.0, low_open=True)
    speed_kp: float = param(50.0, 'Governor proportional gain', '(rev/s)/(m/s)', 0.0, 1e4)
    speed_ki: float = param(5.0, 'Governor integral gain', '(rev/s)/m', 0.0, 1e4)
    shaft_speed_max: float = param(15.0, 'Shaft speed limit', 'rev/s', 0.0, 1e3, low_open=True)
    wake_fraction: float = param(0.2, 'Wake fraction w', '1', 0.0, 0.9)
    thrust_coefficient: float = param(0.59, 'K_T, used for the slipstream only', '1', 0.0, 5.0,
                                      low_open=True)
    slipstream_factor: float = param(0.95, 'Slipstream factor k', '1', 0.0, 5.0)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)


# Prime coefficients (docs/plant.md, Abkowitz 1980).
M_P = 0.0181
M_XUDOT = 0.0188     # m' - X'_udot
M_YVDOT = 0.0352     # m' - Y'_vdot
I_NRDOT = 0.00222    # I'_z - N'_rdot
Y_RDOT = 0.0
N_VDOT = 0.0
X_VR_M = 0.0266      # X'_vr + m'
X_VV = -0.006
X_RR = 0.00515
X_EE = -0.00224
X_VVRR = -0.00715
Y_0 = 1.90e-6
N_0 = -0.00028
Y_V = -0.0261
Y_R = 0.00365
Y_D = 0.00508
Y_VRR = -0.0450
Y_EEE = -0.00185
N_V = -0.0105
N_R = -0.00480
N_D = -0.00283
N_VRR = 0.00611
N_EEE = 0.00116
T_UU = -0.962e-5
T_UN = -0.446e-5
C_R = 0.00226
RHO = 1025.0
U_EPS = 1e-3  # [m/s] floor of U and c in divisions


class EssoOsaka:
    """The plant: derived constants of one :class:`ShipParams`, pure ``rhs`` and ``step``."""

    def __init__(self, p: ShipParams, u_equilibrium: float,
                 current: tuple[Any, Any] | None = None) -> None:
        """
        Derive the constants; c0 is taken at straight-ahead equilibrium at u_equilibrium.

        :param current: (V_c [m/s], beta_c [rad]) in place of the parameters' current, floats or
            arrays with one element per run (a batch of ships that differ only in the current)
        """
        self.p = p
        lam = p.scale
        self.L = L = 325.0 / lam
        self.B = 53.0 / lam
        self.T = 21.73 / lam
        self.Cb = 0.831
        self.xg = (10.30 / lam) / L
        self.A_R = 119.817 / lam ** 2
        self.D = 9.10 / lam
        self.A_P = math.pi * (self.D / 2.0) ** 2
        self.U_max = 16.0 * KNOT / math.sqrt(lam)
        self.S = L * (1.7 * self.T + self.B * self.Cb)
        rp = 0.5 * RHO
        self.rp = rp
        self.m11 = M_XUDOT * rp * L ** 3
        a = M_YVDOT * rp * L ** 3
        b = (M_P * self.xg - Y_RDOT) * rp * L ** 4
        c = (M_P * self.xg - N_VDOT) * rp * L ** 4
        d = I_NRDOT * rp * L ** 5
        det = a * d - b * c
        self.inv = (d / det, -b / det, -c / det, a / det)
        self.literal = p.model_variant == 'literal'
        self.set_environment(p, current)
        self._k = self._constants()
        #: the constants :meth:`forces` reads, in its order (locals cost less than dict lookups)
        self._kv = tuple(self._k[name] for name in (
            'uu', 'un', 'nn', 'vv', 'ee', 'rr', 'vr', 'vvrr', 'y0', 'yv', 'yd2', 'l3', 'yd3',
            'yvrr', 'yeee', 'n0', 'nv', 'nd3', 'l4', 'nd4', 'nvrr', 'neee'))
        w, ratio = p.wake_fraction, self.A_P / self.A_R
        #: constants of the inflow: 1 - w, (1 - w)^2, (8 / pi) K_T f_T, k, A_P / A_R and
        #: (1 - A_P / A_R) (1 - w)^2
        self._inflow = (1 - w, (1 - w) ** 2,
                        (8.0 / math.pi) * p.thrust_coefficient * p.thrust_factor,
                        p.slipstream_factor, ratio, (1 - ratio) * (1 - w) ** 2)
        #: rudder inflow at the initial straight-ahead equilibrium (u0, n0)
        self.c0 = self.rudder_inflow(u_equilibrium, self.shaft_speed_for(u_equilibrium))[0]
        sy = 1.0 if self.literal else -1.0
        #: the other numbers :meth:`forces` reads, the products of constants formed as it
        #: would form them: c0, L, U_max, the sway sign, M_P x_G', sy Y'_d rho' L^2,
        #: sy 0.5 Y'_d rho' L^3 and 0.5 N'_d rho' L^4
        self._kf = (self.c0, L, self.U_max, sy, M_P * self.xg, sy * self._k['yd2'],
                    sy * 0.5 * self._k['yd3'], 0.5 * self._k['nd4'])

    # --- auxiliaries --------------------------------------------------------------------------
    def induced_velocity(self, u: float, n: float, xp: Ops | None = None) -> float:
        """Induced axial velocity uA behind the propeller disk [m/s] (``xp``: ops of u)."""
        return self.rudder_inflow(u, n, xp)[1]

    def rudder_inflow(self, u: float, n: float, xp: Ops | None = None) -> tuple[float, float]:
        """
        Return (c, uA): rudder inflow speed [m/s] (variant rule) and induced velocity [m/s].

        The one home of both (:meth:`induced_velocity` reads uA here, :meth:`forces` both,
        without a second frame per call).
        """
        xp = xp or ops(u)
        w1, w1sq, kt8, k, ratio, rest = self._inflow
        # uA = -(1 - w) u + sqrt((1 - w)^2 u^2 + (8 / pi) K_T f_T (n D)^2), f_T = thrust_factor
        uA = -w1 * u + xp.sqrt(w1sq * u * u + kt8 * (n * self.D) ** 2)
        # rest = (1 - A_P / A_R) (1 - w)^2
        if self.literal:
            c2 = (ratio * (w1 * u + k * uA)) ** 2 + rest * u * u
        else:
            c2 = ratio * (w1 * u + k * uA) ** 2 + rest * u * u
        return xp.sqrt(c2), uA

    def shaft_speed_for(self, u: float) -> float:
        """Shaft speed n [rev/s] that holds surge speed u [m/s] in steady straight motion."""
        L = self.L
        a = self.p.thrust_factor * self.p.thrust_nn * L ** 4
        b = self.p.thrust_factor * T_UN * L ** 3 * u
        c = (T_UU * L * L - C_R * self.S) * u * u
        return (-b + math.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)

    @functools.cached_property
    def feed_forward_shaft_speed(self) -> float:
        """n_ss(u_d) [rev/s]: :meth:`shaft_speed_for` the governor's ``desired_speed``, once."""
        return self.shaft_speed_for(self.p.desired_speed)

    def set_environment(self, p: ShipParams, current: tuple[Any, Any] | None) -> None:
        """Set the current (given, or the parameters') and the parameters' wind."""
        if current is None:
            current = (p.current_speed, math.radians(p.current_direction_deg))
        self.Vc, self.beta_c = current
        #: the current's velocity in NED (north, east) [m/s]
        xp = ops(self.beta_c)
        self.current_ned = (self.Vc * xp.cos(self.beta_c), self.Vc * xp.sin(self.beta_c))
        self.set_wind(p.wind_speed, math.radians(p.wind_direction_deg), on=p.wind_speed > 0.0)

    def set_wind(self, speed: Any, from_rad: Any, on: bool = True) -> None:
        """
        Set the true wind (speed [m/s], direction it comes from [rad]) held from now on.

        ``on=False`` removes the wind force altogether (the default without ``wind_speed``);
        with it on, a calm (speed 0) still leaves the air drag of the ship's own motion.
        """
        self.wind_ned = wind_velocity_ned(speed, from_rad) if on else None
        rate = self.p.rudder_rate_limit
        #: what :meth:`derivative` reads of the plant (set with the environment): (m' -
        #: X'_udot) rho' L^3, the inverse sway-yaw mass matrix, -+ the rudder rate limit, the
        #: servo's time constant, the current in NED and whether there is wind
        self._dk = (self.m11, *self.inv, -rate, rate, self.p.rudder_time_constant,
                    *self.current_ned, self.wind_ned is not None)

    def current_body(self, psi: float) -> tuple[float, float]:
        """Return the current in body axes (u_c, v_c) [m/s] at heading psi [rad]."""
        return current_body(self.Vc, self.beta_c, psi)

    # --- dynamics -----------------------------------------------------------------------------
    def forces(self, u: float, v: float, r: float, delta: float, n: float,
               xp: Ops | None = None) -> tuple[float, float, float]:
        """Hydrodynamic, propeller and rudder forces X, Y [N] and moment N [N m], SNAME delta."""
        (k_uu, k_un, k_nn, k_vv, k_ee, k_rr, k_vr, k_vvrr, k_y0, k_yv, k_yd2, k_l3, k_yd3,
         k_yvrr, k_yeee, k_n0, k_nv, k_nd3, k_l4, k_nd4, k_nvrr, k_neee) = self._kv
        c0, L, U_max, sy, mpxg, sy_yd2, sy_yd3, nd4 = self._kf
        xp = xp or ops(u)
        uu, vv = u * u, v * v
        U = xp.maximum(xp.sqrt(uu + vv), U_EPS)
        c, uA = self.rudder_inflow(u, n, xp)
        c = xp.maximum(c, U_EPS)
        dc = c - c0
        if sy > 0.0:      # literal
            e = delta * (v / c) + r * L / (2.0 * c)
            C = u * U / U_max
        else:
            e = delta - v / c + 0.5 * L * r / c
            C = u
        # Products used more than once (fewer operations on arrays of runs).
        c2 = c * c
        c2e2 = c2 * (e * e)
        c2e3 = c2e2 * e
        c2d = c2 * delta
        ua2 = 0.25 * uA * uA
        vr = v * r
        rr = r * r
        Uv = U * v
        dcv = dc * v
        dcr = dc * r
        vrr_U = v * rr / U
        X = (k_uu * uu + k_un * (u * n) + k_nn * (n * n) + k_vv * vv
             + k_ee * c2e2 + k_rr * rr + k_vr * vr + k_vvrr * (vr * vr) / (U * U))
        Y = (k_y0 * ua2 + k_yv * Uv + sy_yd2 * dcv
             + (Y_R * U - M_P * C) * (k_l3 * r) - sy_yd3 * dcr
             + k_yd2 * c2d + k_yvrr * vrr_U + k_yeee * c2e3)
        N = (k_n0 * ua2 + k_nv * Uv - k_nd3 * dcv
             + (N_R * U - mpxg * C) * (k_l4 * r) + nd4 * dcr
             + k_nd3 * c2d + k_nvrr * vrr_U + k_neee * c2e3)
        return X, Y, N

    def _constants(self) -> dict[str, float]:
        """Products of prime coefficients, rho' and powers of L used by :meth:`forces`."""
        L, rp = self.L, self.rp
        L2, L3, L4, L5 = L ** 2, L ** 3, L ** 4, L ** 5
        f = self.p.thrust_factor
        return {
            'uu': rp * (T_UU * L2 - C_R * self.S), 'un': rp * T_UN * L3 * f,
            'nn': rp * self.p.thrust_nn * L4 * f, 'vv': X_VV * rp * L2, 'ee': X_EE * rp * L2,
            'rr': (X_RR + M_P * self.xg) * rp * L4, 'vr': X_VR_M * rp * L3,
            'vvrr': X_VVRR * rp * L4,
            'y0': Y_0 * rp * L2, 'yv': Y_V * rp * L2, 'yd2': Y_D * rp * L2, 'yd3': Y_D * rp * L3,
            'l3': rp * L3, 'l4': rp * L4, 'yvrr': Y_VRR * rp * L4, 'yeee': Y_EEE * rp * L2,
            'n0': N_0 * rp * L3, 'nv': N_V * rp * L3, 'nd3': N_D * rp * L3, 'nd4': N_D * rp * L4,
            'nvrr': N_VRR * rp * L5, 'neee': N_EEE * rp * L3,
        }

    def rhs(self, t: float, x: tuple[Any, ...], delta_c: Any, n: Any) -> tuple[Any, ...]:
        """State derivative of ``x`` (see module docstring) for inputs delta_c [rad], n [rev/s]."""
        del t
        return self.derivative(ops(x[0]), saturate(delta_c, self.p.rudder_limit), n, x)

    def derivative(self, xp: Ops, target: Any, n: Any, x: tuple[Any, ...]) -> tuple[Any, ...]:
        """
        :meth:`rhs` with its inputs prepared once per step (the one home of the equations).

        :param xp: the op namespace of the state's components
        :param target: the rudder command clipped to the rudder limit [rad]
        :param n: shaft speed [rev/s]
        :param x: state (see module docstring)
        """
        u, v, r, _xn, _ye, psi, delta = x
        X, Y, N = self.forces(u, v, r, rudder_to_sname(delta), n, xp)
        m11, i11, i12, i21, i22, nrate, rate, tau, cn, ce, wind = self._dk
        ddelta = xp.clip((target - delta) / tau, nrate, rate)   # saturate(., rate), no frame
        vn, ve = body_to_ned(u, v, psi, xp)
        if wind:
            uc, vc = self.current_body(psi)
            xw, yw, nw = wind_force(u + uc, v + vc, psi, self.wind_ned, self.L, xp)
            X, Y, N = X + xw, Y + yw, N + nw
        return (X / m11,
                i11 * Y + i12 * N,
                i21 * Y + i22 * N,
                vn + cn,
                ve + ce,
                r,
                ddelta)

    def step(self, x: ShipState, delta_c: Any, n: Any, dt: float) -> ShipState:
        """Integrate over dt [s] with RK4 substeps no longer than ``integration_step``."""
        steps = max(int(math.ceil(dt / self.p.integration_step - 1e-9)), 1)
        h = dt / steps
        xp = ops(x.u_r)
        lim = self.p.rudder_limit
        target = saturate(delta_c, lim)     # the command is held over the step: clipped once
        deriv = self.derivative
        if xp is SCALAR:    # one ship: the state tuple as it is, RK4's sequence form
            s = x
            f = functools.partial(deriv, xp, target, n)   # no Python frame per call
            rk4 = sequence_rk4(7)       # rk4_step's sequence form, without its dispatch
            for _ in range(steps):
                s = rk4(f, s, h)
        else:
            # Many ships: the state as one (7, runs) array, so that RK4 adds whole states.
            s = xp.stack(x)
            stack = xp.stack

            def f(y: Any) -> Any:
                return stack(deriv(xp, target, n, y))
            if xp.traced:   # JAX: the substeps as one loop (the right-hand side traced once)
                s = xp.repeat(lambda y: rk4_step(f, y, h, xp), steps, s)
            else:
                for _ in range(steps):
                    s = rk4_step(f, s, h, xp)
        u_r, v_r, r, xn, ye, psi, delta = s
        return new_tuple(ShipState, (u_r, v_r, r, xn, ye, xp.wrap_to_pi(psi),
                                     saturate(delta, lim, xp)))

    def over_ground(self, x: ShipState) -> tuple[float, float]:
        """Body velocity over ground (u, v) [m/s] = relative velocity + current."""
        uc, vc = self.current_body(x.psi)
        return x.u_r + uc, x.v_r + vc


class GovernorState(NamedTuple):
    """Surge-speed governor state: integral of the speed error [m] (a named tuple)."""

    integral: Any = 0.0


def governor_step(state: GovernorState, u_r: Any, dt: float, plant: EssoOsaka
                  ) -> tuple[Any, GovernorState]:
    """
    Shaft speed n [rev/s] holding ``desired_speed`` through the water: feed-forward + PI.

    n = n_ss(u_d) + kp (u_d - u_r) + ki integral(u_d - u_r), limited to [0, shaft_speed_max];
    the integral stops while the limit is active in the direction it would push.
    """
    p = plant.p
    err = p.desired_speed - u_r
    n_ff = plant.feed_forward_shaft_speed     # shaft_speed_for(desired_speed), made once
    n_u = n_ff + p.speed_kp * err + p.speed_ki * state.integral
    xp = ops(u_r)
    n = xp.clip(n_u, 0.0, p.shaft_speed_max)
    integral = state.integral
    if dt > 0.0:
        windup = ((n_u > p.shaft_speed_max) & (err > 0)) | ((n_u < 0.0) & (err < 0))
        integral = xp.where(windup, integral, integral + err * dt)
    return n, new_tuple(GovernorState, (integral,))


def advance(plant: EssoOsaka, x: ShipState, gov: GovernorState, delta_c: Any, dt: float
            ) -> tuple[ShipState, GovernorState, Any]:
    """
    One control period of the ship from t_k to t_k + dt: the governor, then the plant.

    The governor sets the shaft speed from the state at t_k (:func:`governor_step`)::

        n = clip(n_ss(u_d) + k_p (u_d - u_r) + k_i integral(u_d - u_r) dt, 0, n_max)

    and the plant (:meth:`EssoOsaka.rhs`, RK4 at ``integration_step``) is integrated over dt
    with n and the rudder command held::

        (m' - X'_udot) rho' L^3 u_r_dot = X(u_r, v_r, r, delta, n)
        M_vr [v_r_dot, r_dot] = [Y, N](u_r, v_r, r, delta, n)
        x_dot = u_r cos psi - v_r sin psi + V_c cos beta_c,   psi_dot = r
        y_dot = u_r sin psi + v_r cos psi + V_c sin beta_c
        delta_dot = clip((clip(delta_c, +-delta_max) - delta) / T_delta, +-delta_dot_max)

    Floats for one ship or arrays for many, like the rest of the plant.

    :param x: state at t_k (velocities through the water [m/s, rad/s], pose in NED [m, rad],
        rudder [rad])
    :param gov: governor state after the previous period
    :param delta_c: rudder command [rad], positive turns to starboard
    :param dt: control period [s]
    :returns: (state at t_k + dt, new governor state, shaft speed n held over the period
        [rev/s])
    """
    n, gov = governor_step(gov, x.u_r, dt, plant)
    return plant.step(x, delta_c, n, dt), gov, n


def initial_state(p: ShipParams) -> ShipState:
    """Return the scenario's initial state: at (x0, y0), heading psi0, surge u0, at rest in yaw."""
    return ShipState(p.u0, 0.0, 0.0, p.x0, p.y0, wrap_to_pi(math.radians(p.psi0_deg)), 0.0)
