"""Tapered-cantilever FM gyroscope: DQM statics/eigen-analysis and the reduced-order model.

Reference model (host side) for a cantilever whose thickness ``a(x) = a0 (1 - alpha4 x/L)`` and
width ``b(x) = b0 (1 - alpha5 x/L)`` vary linearly, carrying a point tip mass ``M`` that is
pulled by two electrodes (drive ``w``/z and sense ``v``/y) with a fringing-field corrected
parallel-plate force. The base rotates at ``Omega`` about the beam axis x.

Everything below is dimensionless unless a name says otherwise:
``x = x_phys/L``, ``w = w_phys/d_w``, ``v = v_phys/d_v``, ``t = t_phys*tau``,
``Omega = Omega_phys/tau`` with ``tau = sqrt(E I01 / (m0 L^4))`` [rad/s],
``I01 = a0 b0^3/12`` (reference for *both* directions, so the sense stiffness carries the
factor ``I02/I01 = (a0/b0)^2``; the paper assumes ``a0 = b0``).

Governing equations as implemented (derived from the energies of the model, see
tools/docs/fm-beam.md; ``'`` is d/dx, dots are d/dt, ``dr = d_v/d_w``)::

  (Ieta w'')'' + m w.. - (Jeta w..')' - Om^2 m w + Om^2 (Jzeta w')'
      + dr Om [2 m v. - ((Jeta+Jzeta) v.')'] = 0
  (Izeta v'')'' + m v.. - (Jzeta v..')' - Om^2 m v + Om^2 (Jeta v')'
      - Om/dr [2 m w. - ((Jeta+Jzeta) w.')'] = 0
  x=0: w = w' = v = v' = 0;   x=1: w'' = v'' = 0 and the shear conditions
  (Ieta w'')' - Jeta w..' + Om^2 Jzeta w' - dr Om (Jeta+Jzeta) v.' - Mr w.. - 2 dr Mr Om v.
      + Mr Om^2 w = -F_w(w),      F_w(w) = alpha_w V_w^2 [1/(1-w)^2 + (beta_F/b_M*)/(1-w)]
  (and the mirror for v with h_M*, sign of the Coriolis terms flipped).

The rotary-inertia Coriolis terms ``(Jeta+Jzeta)`` are absent in the paper's eqs. (13)-(15);
they are O(a0^2/L^2) ~ 4e-6 and are kept here (``rotary_gyro=False`` drops them).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.polynomial import Chebyshev, Polynomial

__all__ = [
    "BeamParams", "Profiles", "cgl_points", "dqm_weights", "DQM",
    "static_deflection", "pull_in_voltage", "pull_in_lumped", "tip_compliance",
    "direction_modes", "coupled_frequencies", "fit_mode", "rom_coefficients",
    "estimator_config", "cantilever_tip_mass_beta", "frequency_equation",
]

DRIVE = "drive"
SENSE = "sense"


# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BeamParams:
    """Physical parameters (SI). Defaults: eq. (17) of the source paper.

    ``A_w``/``A_v`` default to the paper's 3.92e-12 m^2; with it the prismatic pull-in voltage
    is ~49 V, not the paper's 4.95 V (see the docs: the paper's figures need 100x that area).
    ``drive_fringe`` selects the fringing length of the drive gap: ``"b_M"`` (eqs. 4, 15) or
    ``"h_M"`` (eq. 36).
    """

    L: float = 400e-6            # beam length [m]
    a0: float = 2.8e-6           # thickness at the root [m] (bending in the sense direction)
    b0: float = 2.8e-6           # width at the root [m] (bending in the drive direction)
    alpha4: float = 0.0          # thickness shape factor [-]
    alpha5: float = 0.0          # width shape factor [-]
    E: float = 1.6e11            # Young's modulus [Pa]
    rho: float = 2300.0          # density [kg/m^3]
    M: float = 7.2128e-12        # tip mass [kg]
    d_w: float = 2e-6            # drive gap [m]
    d_v: float = 2e-6            # sense gap [m]
    A_w: float = 3.92e-12        # drive electrode area [m^2]
    A_v: float = 3.92e-12        # sense electrode area [m^2]
    h_M: float = 12e-6           # tip-mass thickness [m] (sense fringing length)
    b_M: float = 25e-6           # tip-mass width [m] (drive fringing length)
    beta_F: float = 0.65         # fringing-field parameter [-]
    eps0: float = 8.854e-12      # permittivity [F/m]
    drive_fringe: str = "b_M"    # "b_M" (eqs. 4/15) or "h_M" (eq. 36)
    rotary_inertia: bool = True  # keep the J terms at all
    rotary_gyro: bool = True     # keep the rotary-inertia Coriolis coupling (absent in paper)

    def __post_init__(self) -> None:
        for name in ("L", "a0", "b0", "E", "rho", "d_w", "d_v", "A_w", "A_v", "h_M", "b_M",
                     "eps0"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0.0):
                raise ValueError(f"{name} must be finite and > 0 (got {val!r})")
        for name in ("M", "beta_F"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0 (got {val!r})")
        for name in ("alpha4", "alpha5"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val < 1.0):
                raise ValueError(f"{name} must be finite and < 1 (the section must not vanish); "
                                 f"got {val!r}")
        if self.drive_fringe not in ("b_M", "h_M"):
            raise ValueError("drive_fringe must be 'b_M' or 'h_M'")

    def replace(self, **kw) -> "BeamParams":
        return dataclasses.replace(self, **kw)

    # derived quantities ---------------------------------------------------------------------
    @property
    def m0(self) -> float:
        """Mass per length at the root [kg/m]."""
        return self.rho * self.a0 * self.b0

    @property
    def I01(self) -> float:
        """Root second moment for drive bending a0 b0^3/12 [m^4]."""
        return self.a0 * self.b0 ** 3 / 12.0

    @property
    def I02(self) -> float:
        """Root second moment for sense bending a0^3 b0/12 [m^4]."""
        return self.a0 ** 3 * self.b0 / 12.0

    @property
    def tau(self) -> float:
        """Time scale sqrt(E I01/(m0 L^4)) [rad/s]: dimensionless frequency * tau = rad/s."""
        return math.sqrt(self.E * self.I01 / (self.m0 * self.L ** 4))

    @property
    def Mr(self) -> float:
        """Tip-mass ratio M/(m0 L) (= 1.0000 for eq. 17)."""
        return self.M / (self.m0 * self.L)

    @property
    def dr(self) -> float:
        """Gap ratio d_v/d_w."""
        return self.d_v / self.d_w

    def alpha_e(self, direction: str) -> float:
        """Electrostatic group eps0 A L^3 / (2 E I01 d^3) of a direction."""
        if direction == DRIVE:
            return self.eps0 * self.A_w * self.L ** 3 / (2.0 * self.E * self.I01 * self.d_w ** 3)
        return self.eps0 * self.A_v * self.L ** 3 / (2.0 * self.E * self.I01 * self.d_v ** 3)

    def fringe(self, direction: str) -> float:
        """beta_F / (fringing length / gap): the coefficient c in 1 + c (1 - u)."""
        if direction == DRIVE:
            length = self.b_M if self.drive_fringe == "b_M" else self.h_M
            return self.beta_F * self.d_w / length
        return self.beta_F * self.d_v / self.h_M


def _check_direction(direction: str) -> None:
    if direction not in (DRIVE, SENSE):
        raise ValueError(f"direction must be 'drive' or 'sense' (got {direction!r})")


class Profiles:
    """Dimensionless section profiles as exact polynomials in x (Appendix A, corrected).

    m = (1-a4 x)(1-a5 x); Ieta = (1-a4 x)(1-a5 x)^3 [drive]; Izeta = (a0/b0)^2 (1-a4 x)^3 (1-a5 x)
    [sense]; Jeta = b0^2/(12 L^2) Ieta; Jzeta = b0^2/(12 L^2) Izeta  (J normalised by rho A0 L^2).
    """

    def __init__(self, p: BeamParams):
        t = Polynomial([1.0, -p.alpha4])   # thickness ratio a/a0
        b = Polynomial([1.0, -p.alpha5])   # width ratio b/b0
        self.m = t * b
        self.Ieta = t * b ** 3
        self.Izeta = (p.a0 / p.b0) ** 2 * t ** 3 * b
        jscale = (p.b0 ** 2 / (12.0 * p.L ** 2)) if p.rotary_inertia else 0.0
        # J_eta = m b^2/12 / (rho A0 L^2) = (b0^2/(12 L^2)) t b^3 ; J_zeta = (a0^2/(12L^2)) t^3 b
        self.Jeta = jscale * t * b ** 3
        self.Jzeta = jscale * (p.a0 / p.b0) ** 2 * t ** 3 * b

    def stiffness(self, direction: str) -> Polynomial:
        return self.Ieta if direction == DRIVE else self.Izeta

    def own_J(self, direction: str) -> Polynomial:
        """Rotary inertia of the bending direction (multiplies the acceleration)."""
        return self.Jeta if direction == DRIVE else self.Jzeta

    def other_J(self, direction: str) -> Polynomial:
        """Rotary inertia entering the Omega^2 term of a direction."""
        return self.Jzeta if direction == DRIVE else self.Jeta


# --------------------------------------------------------------------------------------------
# Differential quadrature
# --------------------------------------------------------------------------------------------
def cgl_points(n: int) -> np.ndarray:
    """Chebyshev-Gauss-Lobatto points on [0, 1], eq. (22)."""
    if n < 5:
        raise ValueError("DQM needs n >= 5 grid points (4 boundary conditions + 1 equation)")
    j = np.arange(n)
    x = 0.5 * (1.0 - np.cos(j * np.pi / (n - 1)))
    x[0], x[-1] = 0.0, 1.0
    return x


def dqm_weights(x: np.ndarray, order: int = 4) -> list[np.ndarray]:
    """Weighting matrices A^(0..order) for the nodes x (Shu's explicit/recursive formulas).

    A1_ij = P(x_i)/((x_i-x_j) P(x_j)), P(x_i) = prod_{k!=i}(x_i-x_k);
    Ar_ij = r (A(r-1)_ii A1_ij - A(r-1)_ij/(x_i-x_j)) for i != j;  Ar_ii = -sum_{j!=i} Ar_ij.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    P = np.prod(diff, axis=1)
    A1 = (P[:, None] / P[None, :]) / diff
    np.fill_diagonal(A1, 0.0)
    np.fill_diagonal(A1, -A1.sum(axis=1))
    mats = [np.eye(n), A1]
    prev = A1
    for r in range(2, order + 1):
        Ar = r * (np.diag(prev)[:, None] * A1 - prev / diff)
        np.fill_diagonal(Ar, 0.0)
        np.fill_diagonal(Ar, -Ar.sum(axis=1))
        mats.append(Ar)
        prev = Ar
    return mats


class DQM:
    """Per-direction DQM operators on n CGL nodes.

    Rows 0 and 1 hold w(0) = 0 and w'(0) = 0, rows 2..n-3 the field equation, row n-2
    w''(1) = 0 and row n-1 the tip shear condition (the layout of eq. 27).
    For each direction ``K0`` (elastic), ``K2`` (coefficient of Omega^2), ``Mm`` (mass) and
    ``G`` (Coriolis coupling to the *other* direction, coefficient of Omega * d/dt) are kept,
    all in the sign convention ``Mm q.. + Om G q_other. + (K0 + Om^2 K2 - F'(u_s) e e^T) q = f``
    (e = tip unit vector; the electrostatic spring F' is added by the callers).
    """

    def __init__(self, p: BeamParams, n: int = 12):
        self.p = p
        self.n = n
        self.x = cgl_points(n)
        self.A = dqm_weights(self.x, 4)
        self.prof = Profiles(p)
        self.ops = {d: self._operators(d) for d in (DRIVE, SENSE)}

    def _operators(self, d: str) -> dict[str, np.ndarray]:
        p, x, A, pr = self.p, self.x, self.A, self.prof
        n = self.n
        A0, A1, A2, A3, A4 = A
        I = pr.stiffness(d)
        Jown = pr.own_J(d)
        Joth = pr.other_J(d)
        Jsum = pr.Jeta + pr.Jzeta if p.rotary_gyro else Polynomial([0.0])
        m = pr.m
        col = lambda poly: poly(x)[:, None]  # noqa: E731  (nodal values as a column)
        # field rows ---------------------------------------------------------------------
        K0 = col(I) * A4 + 2.0 * col(I.deriv()) * A3 + col(I.deriv(2)) * A2
        K2 = -col(m) * A0 + col(Joth) * A2 + col(Joth.deriv()) * A1
        Mm = col(m) * A0 - col(Jown) * A2 - col(Jown.deriv()) * A1
        Gc = 2.0 * col(m) * A0 - col(Jsum) * A2 - col(Jsum.deriv()) * A1
        # boundary rows (replace equations at the nodes 0, 1, n-2, n-1) --------------------
        zero = np.zeros(n)
        tip = np.zeros(n)
        tip[-1] = 1.0
        for M_ in (K0, K2, Mm, Gc):
            M_[0] = zero
            M_[1] = zero
            M_[n - 2] = zero
        K0[0] = A0[0]
        K0[1] = A1[0]
        K0[n - 2] = A2[n - 1]
        # tip shear, multiplied by -1 so that the mass row is positive:
        # -(I w''' + I' w'') - Om^2 (Joth w' + Mr w) + Jown w..' + Mr w.. + Om(...)v. = F(w)
        I1 = I(1.0)
        dI1 = I.deriv()(1.0)
        K0[n - 1] = -(I1 * A3[n - 1] + dI1 * A2[n - 1])
        K2[n - 1] = -(Joth(1.0) * A1[n - 1] + p.Mr * tip)
        Mm[n - 1] = Jown(1.0) * A1[n - 1] + p.Mr * tip
        Gc[n - 1] = Jsum(1.0) * A1[n - 1] + 2.0 * p.Mr * tip
        sign = 1.0 if d == DRIVE else -1.0
        scale = p.dr if d == DRIVE else 1.0 / p.dr
        return {"K0": K0, "K2": K2, "Mm": Mm, "G": sign * scale * Gc}

    def stiffness(self, d: str, Om: float = 0.0) -> np.ndarray:
        o = self.ops[d]
        return o["K0"] + Om * Om * o["K2"]


# --------------------------------------------------------------------------------------------
# Electrostatics and statics (eqs. 18-29)
# --------------------------------------------------------------------------------------------
def force(u: float, alpha: float, V: float, c: float, k: int = 0) -> float:
    """k-th Taylor coefficient of the tip force alpha V^2 [1/(1-u)^2 + c/(1-u)] at u.

    k=0: the force, k=1: dF/du, k=2: F''/2, k=3: F'''/6 (Appendix B):
    alpha V^2 (k+1 + c (1-u)) / (1-u)^(k+2).
    """
    g = 1.0 - u
    return alpha * V * V * ((k + 1) + c * g) / g ** (k + 2)


def static_deflection(p: BeamParams, direction: str, V: float, n: int = 12, Om: float = 0.0,
                      u0: np.ndarray | None = None, tol: float = 1e-10, maxit: int = 50,
                      dqm: DQM | None = None) -> tuple[np.ndarray, bool, int]:
    """Newton iteration for the static deflection (eqs. 24-29) at DC voltage V [V].

    Returns (nodal deflections u/gap, converged, iterations). ``converged`` is False when
    Newton does not reach ``tol`` or leaves the gap (u_tip >= 1).
    """
    _check_direction(direction)
    if not (math.isfinite(V) and math.isfinite(Om)):
        raise ValueError("V and Om must be finite")
    q = dqm or DQM(p, n)
    K = q.stiffness(direction, Om)
    alpha = p.alpha_e(direction)
    c = p.fringe(direction)
    u = np.zeros(q.n) if u0 is None else np.array(u0, dtype=float)
    step_prev = math.inf
    for it in range(1, maxit + 1):
        ut = u[-1]
        if not ut < 1.0:
            return u, False, it
        R = K @ u
        R[-1] -= force(ut, alpha, V, c, 0)
        J = K.copy()
        J[-1, -1] -= force(ut, alpha, V, c, 1)
        du = np.linalg.solve(J, -R)
        # damp steps that would jump across the electrode
        lam = 1.0
        while u[-1] + lam * du[-1] >= 1.0 and lam > 1e-6:
            lam *= 0.5
        u = u + lam * du
        step = float(np.max(np.abs(du))) * lam
        # converged: the step is below tol, or it stagnates at the rounding floor of the
        # DQM operator (cond ~ n^8; ~1e-9 at n = 24) instead of shrinking quadratically
        if step < tol * (1.0 + np.max(np.abs(u))) or (step < 1e-7 and step > 0.5 * step_prev):
            return u, bool(u[-1] < 1.0), it
        step_prev = step
    return u, False, maxit


def tip_compliance(p: BeamParams, direction: str, n: int = 12, Om: float = 0.0) -> float:
    """Dimensionless tip deflection under a unit dimensionless tip force (linear DQM solve)."""
    q = DQM(p, n)
    f = np.zeros(q.n)
    f[-1] = 1.0
    return float(np.linalg.solve(q.stiffness(direction, Om), f)[-1])


def _stable(p: BeamParams, q: DQM, direction: str, u: np.ndarray, V: float, Om: float) -> bool:
    """Equilibrium is stable when the tangent tip stiffness is positive, i.e. det(J) keeps
    the sign it has at V = 0 (the zero-determinant criterion of the pull-in point)."""
    K = q.stiffness(direction, Om)
    J = K.copy()
    J[-1, -1] -= force(u[-1], p.alpha_e(direction), V, p.fringe(direction), 1)
    s0 = np.linalg.slogdet(K)[0]
    s = np.linalg.slogdet(J)[0]
    return bool(s == s0)


def pull_in_voltage(p: BeamParams, direction: str, n: int = 12, Om: float = 0.0,
                    v_hi: float | None = None, rtol: float = 1e-7) -> tuple[float, float]:
    """Pull-in voltage [V] and the tip deflection/gap just below it.

    Bisection on V: a voltage is 'safe' when Newton, continued from the last safe solution,
    converges to a stable equilibrium (det J same sign as unloaded). The upper bracket is
    found by doubling.
    """
    _check_direction(direction)
    q = DQM(p, n)
    u_lo = np.zeros(q.n)
    V_lo = 0.0
    V_hi = v_hi or 1.0

    def safe(V: float, u_start: np.ndarray) -> tuple[bool, np.ndarray]:
        u, ok, _ = static_deflection(p, direction, V, q.n, Om, u0=u_start, dqm=q, maxit=80)
        return (ok and _stable(p, q, direction, u, V, Om)), u

    # bracket: march up in doubling steps, continuing from the last safe state
    for _ in range(60):
        ok, u = safe(V_hi, u_lo)
        if not ok:
            break
        V_lo, u_lo = V_hi, u
        V_hi *= 2.0
    else:
        raise RuntimeError("no pull-in found")
    while V_hi - V_lo > rtol * V_hi:
        V = 0.5 * (V_lo + V_hi)
        ok, u = safe(V, u_lo)
        if ok:
            V_lo, u_lo = V, u
        else:
            V_hi = V
    return 0.5 * (V_lo + V_hi), float(u_lo[-1])


def pull_in_lumped(compliance: float, alpha: float, c: float) -> tuple[float, float]:
    """Exact pull-in of the point-loaded linear beam (independent of Newton).

    Equilibrium u = C alpha V^2 f(u) with f = 1/(1-u)^2 + c/(1-u), so V^2 = u/(C alpha f(u));
    its maximum over 0 < u < 1 is the pull-in. With g = 1-u the condition d/du = 0 reads
    2 c g^2 + (3 - c) g - 2 = 0 (c = 0: g = 2/3, u = 1/3 and alpha C V^2 = 4/27).
    Returns (V_PI, u_PI).
    """
    if c == 0.0:
        g = 2.0 / 3.0
    else:
        g = (-(3.0 - c) + math.sqrt((3.0 - c) ** 2 + 16.0 * c)) / (4.0 * c)
    u = 1.0 - g
    f = 1.0 / g ** 2 + c / g
    return math.sqrt(u / (compliance * alpha * f)), u


# --------------------------------------------------------------------------------------------
# Eigen-analysis (eqs. 30-35)
# --------------------------------------------------------------------------------------------
def _finite_positive(lam: np.ndarray, big: float = 1e8) -> np.ndarray:
    ok = np.isfinite(lam) & (np.abs(lam) < big)
    return ok


def direction_modes(p: BeamParams, direction: str, n: int = 12, V: float = 0.0,
                    Om: float = 0.0, nmodes: int = 3, dqm: DQM | None = None):
    """Natural frequencies (dimensionless) and nodal mode shapes of one direction, without
    Coriolis coupling (Omega enters only through the centrifugal/rotary Omega^2 terms).

    With V > 0 the operator is linearised about the static deflection (eq. 34).
    Returns (omegas[nmodes], shapes[n, nmodes], u_static[n]); shapes are scaled to a tip
    value of +1.
    """
    _check_direction(direction)
    q = dqm or DQM(p, n)
    K = q.stiffness(direction, Om).copy()
    us = np.zeros(q.n)
    if V != 0.0:
        us, ok, _ = static_deflection(p, direction, V, q.n, Om, dqm=q)
        if not ok or not _stable(p, q, direction, us, V, Om):
            raise ValueError(f"no stable static equilibrium at V = {V} V (beyond pull-in)")
        K[-1, -1] -= force(us[-1], p.alpha_e(direction), V, p.fringe(direction), 1)
    Mm = q.ops[direction]["Mm"]
    lam, vec = scipy.linalg.eig(K, Mm)
    ok = _finite_positive(lam) & (np.abs(lam.imag) < 1e-6 * np.abs(lam)) & (lam.real > 0)
    lam = lam[ok].real
    vec = vec[:, ok].real
    order = np.argsort(lam)[:nmodes]
    om = np.sqrt(lam[order])
    shapes = vec[:, order]
    shapes = shapes / shapes[-1][None, :]
    return om, shapes, us


def coupled_frequencies(p: BeamParams, Om: float, n: int = 12, V_w: float = 0.0,
                        V_v: float = 0.0, nfreq: int = 2, dqm: DQM | None = None) -> np.ndarray:
    """Lowest natural frequencies (dimensionless) of the coupled drive/sense DQM model at the
    dimensionless rate Om (Coriolis terms included).

    The gyroscopic problem (K + lam G + lam^2 M) z = 0 is linear in lam = i omega, not
    in omega^2 as eq. (35) states; it is solved by the first-order companion form with
    scipy.linalg.eig (singular mass rows of the boundary conditions give infinite roots,
    which are discarded).
    """
    q = dqm or DQM(p, n)
    nn = q.n
    Kw = q.stiffness(DRIVE, Om).copy()
    Kv = q.stiffness(SENSE, Om).copy()
    for K, d, V in ((Kw, DRIVE, V_w), (Kv, SENSE, V_v)):
        if V != 0.0:
            us, ok, _ = static_deflection(p, d, V, nn, Om, dqm=q)
            if not ok or not _stable(p, q, d, us, V, Om):
                raise ValueError(f"no stable static equilibrium in {d} at V = {V} V")
            K[-1, -1] -= force(us[-1], p.alpha_e(d), V, p.fringe(d), 1)
    Z = np.zeros((nn, nn))
    K = np.block([[Kw, Z], [Z, Kv]])
    M = np.block([[q.ops[DRIVE]["Mm"], Z], [Z, q.ops[SENSE]["Mm"]]])
    G = Om * np.block([[Z, q.ops[DRIVE]["G"]], [q.ops[SENSE]["G"], Z]])
    N = 2 * nn
    I = np.eye(N)
    A = np.block([[np.zeros((N, N)), I], [-K, -G]])
    B = np.block([[I, np.zeros((N, N))], [np.zeros((N, N)), M]])
    lam = scipy.linalg.eigvals(A, B)
    ok = _finite_positive(lam)
    om = np.sort(np.abs(lam[ok & (lam.imag > 0)].imag))
    return om[:nfreq]


# --------------------------------------------------------------------------------------------
# Euler-Bernoulli closed form (prismatic cantilever with a tip point mass)
# --------------------------------------------------------------------------------------------
def frequency_equation(beta: float, mu: float) -> float:
    """1 + cos b cosh b + b mu (cos b sinh b - sin b cosh b); roots beta_k give
    omega_k = beta_k^2 sqrt(EI/(m L^4)) (mu = M/(m L))."""
    return (1.0 + math.cos(beta) * math.cosh(beta)
            + beta * mu * (math.cos(beta) * math.sinh(beta) - math.sin(beta) * math.cosh(beta)))


def cantilever_tip_mass_beta(mu: float, k: int = 1) -> float:
    """k-th root of :func:`frequency_equation` by bracketing on a fine grid + brentq."""
    from scipy.optimize import brentq
    grid = np.linspace(1e-3, 4.0 * k + 4.0, 4000)
    vals = np.array([frequency_equation(b, mu) for b in grid])
    idx = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]
    if len(idx) < k:
        raise ValueError("root not bracketed")
    i = idx[k - 1]
    return brentq(frequency_equation, grid[i], grid[i + 1], args=(mu,), xtol=1e-14)


# --------------------------------------------------------------------------------------------
# Reduced-order model (eqs. 37-47, Appendices C/D)
# --------------------------------------------------------------------------------------------
def fit_mode(x: np.ndarray, phi: np.ndarray, degree: int) -> Chebyshev:
    """Least-squares polynomial fit of a mode shape, eq. (40): all coefficients a0..a_n2
    free. The polynomial space is that of eq. (40); it is represented in the Chebyshev basis
    on [0, 1] for conditioning (the power basis loses ~1e-6 at degree 30). Derivatives of the
    returned series are taken with respect to x (numpy applies the chain rule)."""
    if degree < 1 or degree >= len(x):
        raise ValueError(f"fit degree must be in 1..{len(x) - 1} for {len(x)} samples")
    return Chebyshev.fit(x, phi, degree, domain=[0.0, 1.0], window=[-1.0, 1.0])


def _gauss(nq: int = 64):
    xg, wg = np.polynomial.legendre.leggauss(nq)
    return 0.5 * (xg + 1.0), 0.5 * wg


def _integ(fun_vals: np.ndarray, w: np.ndarray) -> float:
    return float(np.dot(fun_vals, w))


@dataclass
class RomCoefficients:
    """Dimensionless single-mode ROM: p.. + c1 Om q. + (w1^2 + c2 Om^2) p + c21 p^2 + c31 p^3 = 0,
    q.. - c3 Om p. + (w2^2 + c4 Om^2) q + c22 q^2 + c32 q^3 = 0  (eqs. 41-42, 46-47).

    The modal coordinates are the tip deflections over the gap (shapes scaled to phi(1) = 1).
    ``kappa`` is eq. (45) (= c1/2); ``kappa_sym`` = sqrt(c1 c3)/2 is the normalisation-free
    angular gain that actually sets the frequency split of the coupled pair.
    """

    form: str
    omega1: float
    omega2: float
    c1: float
    c2: float
    c3: float
    c4: float
    c21: float
    c31: float
    c22: float
    c32: float
    kappa: float
    kappa_sym: float
    tau: float
    extra: dict = field(default_factory=dict)

    def dimensional(self) -> dict:
        """Coefficients for physical time: omegas in rad/s, c21..c32 in 1/s^2 (per unit
        tip-deflection/gap), c1..c4 are invariant under the time scaling."""
        t2 = self.tau ** 2
        z = 0.0  # "+ z" turns a signed zero (no DC voltage) into +0.0
        return {
            "omega1": self.omega1 * self.tau, "omega2": self.omega2 * self.tau,
            "c1": self.c1, "c2": self.c2, "c3": self.c3, "c4": self.c4,
            "c21": self.c21 * t2 + z, "c31": self.c31 * t2 + z, "c22": self.c22 * t2 + z,
            "c32": self.c32 * t2 + z,
        }


def rom_coefficients(p: BeamParams, V_w: float = 0.0, V_v: float = 0.0, n: int = 12,
                     degree: int | tuple[int, int] | None = None, form: str = "weak",
                     n_fit: int | None = None) -> RomCoefficients:
    """Galerkin single-mode ROM from DQM mode shapes.

    form="paper": the strong-form integrals of eqs. (38)-(39)/Appendices C-D, with the
      paper's typos corrected (J for I in the mass integrals, c2<->c3 roles of eq. 42, the
      Coriolis sign of eq. 47). The tip mass enters only through phi''' of the fitted shape.
    form="weak": energy-consistent Galerkin projection: modal mass with tip mass and rotary
      inertia, stiffness int I phi''^2 minus the electrostatic spring, Coriolis coupling with
      the tip-mass and rotary contributions. Recommended (it converges fast in the degree).

    ``degree`` = polynomial degree n2 of eq. (40) for (drive, sense); None uses the DQM
    interpolant itself (degree n-1). ``n_fit`` = DQM grid used to sample the shapes for the
    fit (default max(n, degree+1)).
    """
    if form not in ("paper", "weak"):
        raise ValueError("form must be 'paper' or 'weak'")
    if isinstance(degree, int) or degree is None:
        degs = (degree, degree)
    else:
        degs = tuple(degree)
    prof = Profiles(p)
    xg, wg = _gauss(96)
    shapes = {}
    info = {}
    for d, V, deg in ((DRIVE, V_w, degs[0]), (SENSE, V_v, degs[1])):
        nd = n if deg is None else (n_fit or max(n, deg + 1))
        q = DQM(p, nd)
        om, ph, us = direction_modes(p, d, nd, V=V, nmodes=1, dqm=q)
        phi_nodes = ph[:, 0]
        # deg None: the DQM interpolant itself (degree n-1 through the n nodes)
        poly = fit_mode(q.x, phi_nodes, nd - 1 if deg is None else deg)
        # rescale the fitted shape to phi(1) = 1 exactly
        poly = poly / poly(1.0)
        shapes[d] = poly
        info[d] = {"omega_dqm": float(om[0]), "u_static_tip": float(us[-1]), "V": V,
                   "n_dqm": nd, "degree": deg if deg is not None else nd - 1}
    pw, pv = shapes[DRIVE], shapes[SENSE]
    m = prof.m(xg)
    Mr = p.Mr
    Jsum = (prof.Jeta + prof.Jzeta) if p.rotary_gyro else Polynomial([0.0])

    def ev(poly, k):
        return poly.deriv(k)(xg) if k else poly(xg)

    out = {}
    for d, ph, oth in ((DRIVE, pw, pv), (SENSE, pv, pw)):
        I = prof.stiffness(d)
        Jo = prof.own_J(d)
        Jx = prof.other_J(d)
        V = V_w if d == DRIVE else V_v
        us = info[d]["u_static_tip"]
        alpha, c = p.alpha_e(d), p.fringe(d)
        F1 = force(us, alpha, V, c, 1) if V else 0.0
        F2 = force(us, alpha, V, c, 2) if V else 0.0
        F3 = force(us, alpha, V, c, 3) if V else 0.0
        phi0 = ev(ph, 0)
        cross = _integ(m * phi0 * ev(oth, 0), wg)
        if form == "paper":
            s_mass = _integ(m * phi0 * phi0 - Jo(xg) * ev(ph, 2) * phi0
                            - Jo.deriv()(xg) * ev(ph, 1) * phi0, wg)
            s_stiff = _integ((I(xg) * ev(ph, 4) + 2.0 * I.deriv()(xg) * ev(ph, 3)
                              + I.deriv(2)(xg) * ev(ph, 2)) * phi0, wg)
            s_om2 = _integ(-m * phi0 * phi0 + Jx(xg) * ev(ph, 2) * phi0
                           + Jx.deriv()(xg) * ev(ph, 1) * phi0, wg)
            s_gyro = 2.0 * cross
            # strong form: the electrostatic spring is already inside phi''' (mode computed
            # at the DC operating point), nothing is added here.
            ke = 0.0
        else:
            s_mass = _integ(m * phi0 * phi0 + Jo(xg) * ev(ph, 1) ** 2, wg) + Mr * ph(1.0) ** 2
            s_stiff = _integ(I(xg) * ev(ph, 2) ** 2, wg)
            # kinetic terms 1/2 Om^2 (m w^2 + Jx w'^2) + tip: all act as negative stiffness
            s_om2 = (-_integ(m * phi0 * phi0, wg) - Mr * ph(1.0) ** 2
                     - _integ(Jx(xg) * ev(ph, 1) ** 2, wg))
            s_gyro = (2.0 * (cross + Mr * ph(1.0) * oth(1.0))
                      + _integ(Jsum(xg) * ev(ph, 1) * ev(oth, 1), wg))
            ke = F1 * ph(1.0) ** 2
        scale = p.dr if d == DRIVE else 1.0 / p.dr
        out[d] = {
            "omega": math.sqrt((s_stiff - ke) / s_mass) if s_stiff - ke > 0 else float("nan"),
            "gyro": scale * s_gyro / s_mass,
            "om2": s_om2 / s_mass,
            "quad": -F2 * ph(1.0) ** 3 / s_mass,
            "cubic": -F3 * ph(1.0) ** 4 / s_mass,
            "s_mass": s_mass,
        }
    dw, dv = out[DRIVE], out[SENSE]
    c1, c3 = dw["gyro"], dv["gyro"]
    return RomCoefficients(
        form=form, omega1=dw["omega"], omega2=dv["omega"], c1=c1, c2=dw["om2"], c3=c3,
        c4=dv["om2"], c21=dw["quad"], c31=dw["cubic"], c22=dv["quad"], c32=dv["cubic"],
        kappa=0.5 * c1, kappa_sym=0.5 * math.sqrt(c1 * c3) if c1 * c3 > 0 else float("nan"),
        tau=p.tau, extra={"drive": info[DRIVE], "sense": info[SENSE],
                          "shapes": {DRIVE: pw, SENSE: pv}})


def rom_frequencies(r: RomCoefficients, Om: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (43) (linear ROM), dimensionless in and out: (omega_n1, omega_n2)."""
    Om = np.asarray(Om, dtype=float)
    a = r.omega1 ** 2 + r.c2 * Om ** 2
    b = r.omega2 ** 2 + r.c4 * Om ** 2
    s = a + b + r.c1 * r.c3 * Om ** 2
    disc = np.sqrt(np.maximum(s * s - 4.0 * a * b, 0.0))
    return np.sqrt(np.maximum(0.5 * (s - disc), 0.0)), np.sqrt(0.5 * (s + disc))


def half_split_slope(r: RomCoefficients, Om: float, h: float = 1e-6) -> float:
    """(1/2) d(omega_n2 - omega_n1)/dOmega of eq. (43) at the dimensionless rate Om (central
    difference). Tends to kappa_sym = sqrt(c1 c3)/2 for rates well above the mismatch
    |omega1 - omega2| and below the critical rate."""
    lo1, hi1 = rom_frequencies(r, Om + h)
    lo0, hi0 = rom_frequencies(r, Om - h)
    return float(((hi1 - lo1) - (hi0 - lo0)) / (4.0 * h))


def estimator_config(p: BeamParams, V_w: float = 0.0, V_v: float = 0.0, n: int = 16,
                     form: str = "weak") -> dict:
    """Config for the C FM estimator: omegas [rad/s], c1..c4 [-], c21..c32 [1/s^2]."""
    r = rom_coefficients(p, V_w, V_v, n=n, form=form)
    cfg = r.dimensional()
    cfg["meta"] = {
        "alpha4": p.alpha4, "alpha5": p.alpha5, "V_DC1": V_w, "V_DC2": V_v, "form": form,
        "n_dqm": n, "tau_rad_s": p.tau, "kappa": r.kappa, "kappa_sym": r.kappa_sym,
        "modal_coordinate": "tip deflection / gap (phi(1) = 1)",
        "equations": "p'' + c1*W*q' + (omega1^2 + c2*W^2)*p + c21*p^2 + c31*p^3 = 0; "
                     "q'' - c3*W*p' + (omega2^2 + c4*W^2)*q + c22*q^2 + c32*q^3 = 0 "
                     "(W = angular rate [rad/s], time in s)",
    }
    return cfg
