"""
MMG model of the 3.0 m Esso Osaka (``model_variant: mmg``), Froude-scaled to the plant's length.

The equations are the MMG standard form of Yasukawa and Yoshimura (2015, J. Mar. Sci. Technol.
20: 37-52), with the hull's nonlinear sway force and yaw moment as the cross-flow drag of
Yoshimura's low-speed model, which is the form of the coefficients that Miyauchi et al.
(2022, J. Mar. Sci. Technol. 27: 1065-1083) identified for this 3.0 m model from its
free-running tests (the numbers below are theirs, as published; this code is ours). Origin
at midship, x forward, y to starboard, r clockwise; delta positive turns to starboard (the
suite's sign)::

    (m + m_x) u_dot - (m + m_y) v r - x_G m r^2 = X_H + X_P + X_R                  (Y&Y 4)
    (m + m_y) v_dot + x_G m r_dot + (m + m_x) u r = Y_H + Y_R
    (I_zG + x_G^2 m + J_z) r_dot + x_G m v_dot + x_G m u r = N_H + N_R

    X_H = rho/2 L d [(X'_0F + (X'_0A - X'_0F) |beta| / pi) u U + X'_vr v r L]
    Y_H = rho/2 L d [Y'_v v |u| + Y'_r r L u - C_D int |v + C_rY r L x'| (v + C_rY r L x') dx']
                                  (C_rY times ``mmg_crossflow_yaw_factor``, 1 as published)
    N_H = rho/2 L^2 d [N'_v v u + N'_r r L |u| - C_D int |v + C_rN r L x'| (..) x' dx']
                                             (x' over -1/2..1/2, integrated in closed form)
    X_P = (1 - t_P) rho n^2 D^4 K_T(J_P),  K_T = k0 + k1 J + k2 J^2            (Y&Y 9-10)
    J_P = u (1 - w_P) / (n D),  1 - w_P = 1 - w_P0 + tau |beta_P| + C'_P beta_P^2,
    beta_P = v' + x'_P r'  (v' = v / U, r' = r L / U)                   (Miyauchi's wake)
    X_R = -(1 - t_R) F_N sin delta,  Y_R = -(1 + a_H) F_N cos delta,
    N_R = -(x_R + a_H x_H) F_N cos delta                                        (Y&Y 13)
    F_N = rho/2 A_R U_R^2 f_alpha sin alpha_R,  f_alpha = 6.13 Lambda / (2.25 + Lambda)
    u_R = eps sqrt(eta (u_P + kappa (sqrt(u_P^2 + 8 K_T n^2 D^2 / pi) - u_P))^2
                   + (1 - eta) u_P^2),  u_P = u (1 - w_P),  kappa = k_x / eps,
                   eta = D / H_R                                            (Y&Y 26, 27)
    v_R = -gamma_R (v + l_R r),  gamma_R = gamma_P if v + x_R r >= 0 else gamma_N
    alpha_R = delta - atan2(v_R, u_R)                                         (Y&Y 24)

Left out (docs/plant_validation.md): the propeller's second to fourth quadrants (astern speed
or shaft speed) and its side force, Lindenburg's rudder tangential force and roll. The wind
force is :mod:`ship_sim.wind`'s, added by the inherited ``rhs`` when it is on. The whole
model is dimensionless, so the density cancels; the plant length L = 325 m / ``scale``
sets every dimension by Froude similarity from the 3.0 m model.

The state, the rudder servo, the current, RK4 ``step`` and the governor are those of
:mod:`ship_sim.esso_osaka` (this class is an :class:`~ship_sim.esso_osaka.EssoOsaka`
with other forces and masses): one ship (floats) or a fleet (numpy arrays, one element per
run) through :mod:`ship_common.xp`.
"""

import math
from dataclasses import dataclass
from typing import Any

from ship_common.frames import rudder_from_sname
from ship_common.xp import ops, Ops
from ship_sim.esso_osaka import EssoOsaka, RHO, ShipParams, U_EPS

#: Length between perpendiculars of the model the coefficients belong to [m].
L_MODEL = 3.0

# Principal particulars of the 3.0 m model (Miyauchi et al. 2022, Table 1), lengths in L.
B_L = 0.48925 / L_MODEL
D_L = 0.20114 / L_MODEL          # draft d
MASS = 0.27078                   # m' = m / (rho/2 L^2 d)
XG = 0.03119                     # x_G / L
DP_L = 0.084 / L_MODEL           # propeller diameter D
AR_L2 = 0.01063 / L_MODEL ** 2   # rudder area A_R
LAMBDA_R = 1.539                 # rudder aspect ratio
XR = -0.5                        # x_R / L, rudder position

# Identified coefficients (Miyauchi et al. 2022, Table 3), primes on rho/2 L^2 d (masses),
# rho/2 L^4 d (inertia), rho/2 L d U^2 (forces) and rho/2 L^2 d U^2 (moments).
MX = 0.0467                      # m'_x
MY = 0.2579                      # m'_y
IJ = 0.0286                      # (I_zG + J_z)'
X_0F = -0.02139
X_0A = -0.03189
X_VR = -0.0081
Y_V = -0.3728
Y_R = 0.116
N_V = -0.1458
N_R = -0.04849
C_D = 0.9665                     # cross-flow drag coefficient
C_RY = 2.217
C_RN = 0.8097
KT = (0.3278, -0.3323, -0.156)   # K_T(J) = k0 + k1 J + k2 J^2
T_P = 0.22                       # thrust deduction t_P
W_P0 = 0.614                     # wake fraction in straight motion
TAU_P = 0.871
C_P = -0.359
XP = -0.517                      # x'_P, propeller position in the wake model
T_R = 0.19
A_H = 0.393
XH = -0.45                       # x'_H
LR = -1.08                       # l'_R
KX = 0.288                       # k_x, slipstream factor
EPS_R = 1.42                     # epsilon, (1 - w_R) / (1 - w_P)
GAMMA_N = 0.4406
GAMMA_P = 0.3506
F_ALPHA = 6.13 * LAMBDA_R / (2.25 + LAMBDA_R)


def cross_flow_y(a: Any, b: Any, xp: Ops) -> Any:
    """
    Return int_{-1/2}^{1/2} |a + b x| (a + b x) dx in closed form (sway cross-flow integral).

    Without a sign change over the hull (|a| >= |b|/2) it is sign(a) (a^2 + b^2/12); with one,
    [s^2 |s| / 3b] between s0 = a - b/2 and s1 = a + b/2 (b is then not zero).
    """
    s0, s1 = a - 0.5 * b, a + 0.5 * b
    same = xp.abs(a) >= 0.5 * xp.abs(b)
    b_safe = xp.where(same, 1.0, b)
    return xp.where(same, xp.copysign(1.0, a) * (a * a + b * b / 12.0),
                    (s1 * s1 * xp.abs(s1) - s0 * s0 * xp.abs(s0)) / (3.0 * b_safe))


def cross_flow_n(a: Any, b: Any, xp: Ops) -> Any:
    """
    Return int_{-1/2}^{1/2} |a + b x| (a + b x) x dx in closed form (yaw cross-flow integral).

    Without a sign change: |a| b / 6; with one, [s^3 |s| / 4 - a s^2 |s| / 3] / b^2 between
    s0 = a - b/2 and s1 = a + b/2.
    """
    s0, s1 = a - 0.5 * b, a + 0.5 * b
    same = xp.abs(a) >= 0.5 * xp.abs(b)
    b_safe = xp.where(same, 1.0, b)

    def g(s: Any) -> Any:
        return s * s * xp.abs(s) * (0.25 * s - a / 3.0)
    return xp.where(same, xp.abs(a) * b / 6.0, (g(s1) - g(s0)) / (b_safe * b_safe))


@dataclass(frozen=True)
class MmgHull:
    """
    One hull's MMG coefficients and particulars, lengths in L (a ship file's ``mmg`` section).

    ``hull_form`` is ``crossflow`` (Yoshimura's low-speed form, the Esso Osaka of Miyauchi et
    al.) or ``polynomial`` (Yasukawa and Yoshimura's standard method, e.g. the KVLCC2);
    ``wake`` is ``miyauchi`` (1 - w_P0 + tau |beta_P| + C_P beta_P^2) or ``yasukawa``
    ((1 - w_P0) (1 + (1 - exp(-C_1 |beta_P|)) (C_2 - 1)), Y&Y eq. 16). The flow-straightening
    coefficient is ``gamma_pos`` where v + x_gamma L r >= 0, else ``gamma_neg``.
    """

    name: str = 'esso_osaka'
    lpp_full: float = 325.0     #: full-scale length L_pp [m]; the plant's L is lpp_full / scale
    b: float = B_L
    d: float = D_L
    mass: float = MASS
    xg: float = XG
    dp: float = DP_L
    ar: float = AR_L2
    lambda_r: float = LAMBDA_R
    f_alpha: float = F_ALPHA
    xr: float = XR
    mx: float = MX
    my: float = MY
    ij: float = IJ              #: (I_zG + J_z)' on rho/2 L^4 d
    hull_form: str = 'crossflow'
    #: crossflow: X'_0F, X'_0A, X'_vr, Y'_v, Y'_r, N'_v, N'_r, C_D, C_rY, C_rN
    x_0f: float = X_0F
    x_0a: float = X_0A
    x_vr: float = X_VR
    y_v: float = Y_V
    y_r: float = Y_R
    n_v: float = N_V
    n_r: float = N_R
    c_d: float = C_D
    c_ry: float = C_RY
    c_rn: float = C_RN
    #: polynomial (Y&Y eq. 8): X'_0 = -R'_0 and the higher-order derivatives
    x_vv: float = 0.0
    x_rr: float = 0.0
    x_vvvv: float = 0.0
    y_vvv: float = 0.0
    y_vvr: float = 0.0
    y_vrr: float = 0.0
    y_rrr: float = 0.0
    n_vvv: float = 0.0
    n_vvr: float = 0.0
    n_vrr: float = 0.0
    n_rrr: float = 0.0
    kt: tuple[float, float, float] = KT
    t_p: float = T_P
    w_p0: float = W_P0
    wake: str = 'miyauchi'
    tau_p: float = TAU_P
    c_p: float = C_P
    c_1: float = 0.0
    c_2_pos: float = 1.0        #: C_2 where beta_P > 0
    c_2_neg: float = 1.0
    xp: float = XP
    t_r: float = T_R
    a_h: float = A_H
    xh: float = XH
    lr: float = LR
    kappa: float = KX / EPS_R   #: Y&Y's kappa (Miyauchi's k_x / epsilon)
    eps_r: float = EPS_R
    gamma_pos: float = GAMMA_P
    gamma_neg: float = GAMMA_N
    x_gamma: float = XR         #: where the sign of the lateral inflow picks gamma, in L


#: The Esso Osaka of Miyauchi et al. (2022), the numbers above (config/ships/esso_osaka_mmg.yaml).
ESSO_OSAKA_HULL = MmgHull()


class MmgShip(EssoOsaka):
    """The MMG plant: masses and forces of an :class:`MmgHull` scaled to L; the rest inherited."""

    def __init__(self, p: ShipParams, u_equilibrium: float,
                 current: tuple[Any, Any] | None = None,
                 hull: MmgHull = ESSO_OSAKA_HULL) -> None:
        """
        Derive the dimensional constants at L = ``hull.lpp_full`` / ``scale``.

        :param u_equilibrium: unused (kept for the plants' common signature)
        :param current: (V_c [m/s], beta_c [rad]) in place of the parameters' current, floats or
            arrays with one element per run
        :param hull: the hull's coefficients (default: the Esso Osaka)
        """
        del u_equilibrium
        h = self.h = hull
        self.p = p
        self.literal = False
        self.L = L = h.lpp_full / p.scale
        self.B = h.b * L
        self.T = self.d = h.d * L
        self.D = h.dp * L
        self.A_P = math.pi * (self.D / 2.0) ** 2
        self.A_R = h.ar * L * L
        self.H_R = math.sqrt(self.A_R * h.lambda_r)
        self.eta = self.D / self.H_R
        self.xg = h.xg * L
        self.x_R = h.xr * L
        self.l_R = h.lr * L
        self.x_H = h.xh * L
        self.x_gamma = h.x_gamma * L
        #: C_rY of the sway cross-flow integral: as published times the correction factor
        self.c_ry = h.c_ry * p.mmg_crossflow_yaw_factor
        rho = RHO
        self.rho = rho
        q_m = 0.5 * rho * L * L * self.d           # rho/2 L^2 d
        self.q_f = 0.5 * rho * L * self.d          # force scale on a speed squared
        self.q_n = self.q_f * L                    # moment scale on a speed squared
        m = h.mass * q_m
        self.m, self.mx, self.my = m, h.mx * q_m, h.my * q_m
        self.m11 = m + self.mx
        a = m + self.my
        b = c = self.xg * m
        d = h.ij * q_m * L * L + self.xg ** 2 * m
        det = a * d - b * c
        self.inv = (d / det, -b / det, -c / det, a / det)
        self.set_environment(p, current)
        self.c0 = 0.0

    # --- auxiliaries --------------------------------------------------------------------------
    def thrust_n2d2(self, u_p: Any, n: Any) -> Any:
        """
        K_T n^2 D^2 [m^2/s^2] at propeller inflow u_p [m/s] and shaft speed n [rev/s].

        K_T(J) n^2 D^2 with J = u_p / (n D) expanded (k0 n^2 D^2 + k1 n D u_p + k2 u_p^2), so
        that n = 0 needs no division.
        """
        kt = self.h.kt
        nd = n * self.D
        return kt[0] * nd * nd + kt[1] * nd * u_p + kt[2] * u_p * u_p

    def shaft_speed_for(self, u: float) -> float:
        """
        Shaft speed n [rev/s] that holds surge speed u [m/s] in steady straight motion.

        X_H + X_P = 0 at v = r = delta = 0: rho/2 L d X'_0 u^2 + (1 - t_P) rho D^2
        (k0 n^2 D^2 + k1 n D u_P + k2 u_P^2) = 0 with u_P = (1 - w_P0) u, solved for n > 0
        (X'_0 is X'_0F of the cross-flow form, -R'_0 of the polynomial one).
        """
        h = self.h
        D = self.D
        u_p = (1.0 - h.w_p0) * u
        a = h.kt[0] * D * D
        b = h.kt[1] * D * u_p
        c = h.kt[2] * u_p * u_p + 0.5 * self.L * self.d * h.x_0f * u * u / ((1.0 - h.t_p) * D * D)
        return (-b + math.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)

    # --- dynamics -----------------------------------------------------------------------------
    def hull_forces(self, u: Any, v: Any, rL: Any, U: Any, xp: Ops) -> tuple[Any, Any, Any]:
        """Return the hull's X_H, Y_H [N] and N_H [N m] (``rL``: r L [m/s], U >= U_EPS)."""
        h = self.h
        if h.hull_form == 'crossflow':
            beta = xp.abs(xp.atan2(v, u))
            x0 = h.x_0f + (h.x_0a - h.x_0f) * beta / math.pi
            XH = self.q_f * (x0 * u * U + h.x_vr * v * rL)
            YH = self.q_f * (h.y_v * v * xp.abs(u) + h.y_r * rL * u
                             - h.c_d * cross_flow_y(v, self.c_ry * rL, xp))
            NH = self.q_n * (h.n_v * v * u + h.n_r * rL * xp.abs(u)
                             - h.c_d * cross_flow_n(v, h.c_rn * rL, xp))
            return XH, YH, NH
        # Y&Y eq. (8): the hull forces as polynomials of v' = v / U and r' = r L / U.
        vp, rp = v / U, rL / U
        vv, rr = vp * vp, rp * rp
        U2 = U * U
        XH = self.q_f * U2 * (h.x_0f + h.x_vv * vv + h.x_vr * vp * rp + h.x_rr * rr
                              + h.x_vvvv * vv * vv)
        YH = self.q_f * U2 * (h.y_v * vp + h.y_r * rp + h.y_vvv * vv * vp + h.y_vvr * vv * rp
                              + h.y_vrr * vp * rr + h.y_rrr * rr * rp)
        NH = self.q_n * U2 * (h.n_v * vp + h.n_r * rp + h.n_vvv * vv * vp + h.n_vvr * vv * rp
                              + h.n_vrr * vp * rr + h.n_rrr * rr * rp)
        return XH, YH, NH

    def wake(self, v: Any, rL: Any, U: Any, xp: Ops) -> Any:
        """Return 1 - w_P in manoeuvring motion (the hull's ``wake`` model)."""
        h = self.h
        if h.wake == 'miyauchi':
            beta_p = (v + h.xp * rL) / U
            return xp.clip(1.0 - h.w_p0 + h.tau_p * xp.abs(beta_p) + h.c_p * beta_p * beta_p,
                           1e-6, 1.0)
        # Y&Y eq. (16): beta_P = beta - x'_P r', beta = atan(-v / u)
        beta_p = -(v + h.xp * rL) / U
        c_2 = xp.where(beta_p > 0.0, h.c_2_pos, h.c_2_neg)
        return (1.0 - h.w_p0) * (1.0 + (1.0 - xp.exp(-h.c_1 * xp.abs(beta_p))) * (c_2 - 1.0))

    def forces(self, u: Any, v: Any, r: Any, delta: Any, n: Any,
               xp: Ops | None = None) -> tuple[Any, Any, Any]:
        """
        Return X, Y [N] and N [N m] with the inertial terms of (Y&Y 4) on the right-hand side.

        ``delta`` is in SNAME's sign (the caller's convention, :meth:`EssoOsaka.rhs`); the
        model's own sign is the suite's. X includes (m + m_y) v r + x_G m r^2, Y and N the
        -(m + m_x) u r and -x_G m u r terms, so that the inherited ``rhs`` divides by m + m_x
        and the sway-yaw mass matrix only.
        """
        xp = xp or ops(u)
        h = self.h
        delta = rudder_from_sname(delta)
        L = self.L
        U = xp.maximum(xp.sqrt(u * u + v * v), U_EPS)
        rL = r * L
        XH, YH, NH = self.hull_forces(u, v, rL, U, xp)
        # Propeller: wake in manoeuvring motion, thrust with the thrust deduction.
        u_p = u * self.wake(v, rL, U, xp)
        ktn2d2 = self.thrust_n2d2(u_p, n)
        D2 = self.D * self.D
        XP_ = (1.0 - h.t_p) * self.rho * D2 * ktn2d2
        # Rudder: inflow with the propeller slipstream, flow straightening, normal force.
        kappa = h.kappa
        slip = xp.sqrt(xp.maximum(u_p * u_p + (8.0 / math.pi) * ktn2d2, 0.0))
        jet = u_p + kappa * xp.maximum(slip - u_p, 0.0)
        u_R = h.eps_r * xp.sqrt(self.eta * jet * jet + (1.0 - self.eta) * u_p * u_p)
        gamma = xp.where(v + self.x_gamma * r >= 0.0, h.gamma_pos, h.gamma_neg)
        v_R = -gamma * (v + self.l_R * r)
        alpha = delta - xp.atan2(v_R, u_R)
        FN = 0.5 * self.rho * self.A_R * (u_R * u_R + v_R * v_R) * h.f_alpha * xp.sin(alpha)
        sd, cd = xp.sin(delta), xp.cos(delta)
        XR_ = -(1.0 - h.t_r) * FN * sd
        YR_ = -(1.0 + h.a_h) * FN * cd
        NR_ = -(self.x_R + h.a_h * self.x_H) * FN * cd
        mxg = self.xg * self.m
        ur = u * r
        X = XH + XP_ + XR_ + (self.m + self.my) * v * r + mxg * r * r
        Y = YH + YR_ - self.m11 * ur
        N = NH + NR_ - mxg * ur
        return X, Y, N


#: The Esso Osaka's MMG plant (the default hull of :class:`MmgShip`).
MmgEssoOsaka = MmgShip
