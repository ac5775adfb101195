"""Reference model of a ring CVG driven by a sampled angular rate (stepwise / piecewise-linear).

Written from the equations of motion of a perfect ring Coriolis vibratory gyroscope with the
rate approximated by zero- and first-order B-splines (Basarab & Lunin, Mathematics 9 (2021)
292), with every formula re-derived here (see tools/docs/cvg.md for the derivations and the
paper's errata). Independent of the C library.

Model, eq. (1) in component form (the model; the matrix form with J = [[0,-1],[1,0]] has the
opposite sign of the J terms)::

    x1'' + (w^2 - W^2) x1 + 2 K W x2' + K W' x2 = 0
    x2'' + (w^2 - W^2) x2 - 2 K W x1' - K W' x1 = 0

W(t) is the angular rate, w the natural frequency, K the coupling (Bryan) factor, all
dimensionless (time in units of the model's time scale).

Change of variables: x = A(gamma) y, A = rotation by 2*gamma, gamma(t) = (K/2) int W. Each y_i
then obeys the scalar equation (11)::

    y'' + q(t) y = 0,   q = w^2 - (1 - K^2) W^2,

and the initial conditions are (derived, not the paper's misprinted eq. (13))::

    y(t0) = x(t0),  y'(t0) = x'(t0) - K W(t0) J x(t0)  i.e.
    y1' = x1' + K W x2,  y2' = x2' - K W x1.

Segment propagators (2x2 transition matrices M acting on (y, y') over one segment of length h
with the rate W0 + c*tau, c = (W1 - W0)/h) are provided by several independent methods:

* ``"const"``   closed form (c = 0): cos/sin, cosh/sinh or the free particle.
* ``"taylor"``  the robust default: Taylor series of y'' = -q y (q quadratic in tau, so the
  coefficients obey a 4-term recurrence) on sub-steps short enough that no term exceeds the
  solution size; bounded work for any input.
* ``"series"``  the paper's power series (25) of the Weber equation in z (40 terms).
* ``"darwin"``  the corrected Darwin (WKB) expansion (26) in the oscillatory region.
* ``"mp"``      the Taylor recurrence in mpmath arbitrary precision (oracle).
* ``"odefun"``  mpmath.odefun on y'' + q y = 0 (independent oracle).
* ``"pcf"``     mpmath parabolic cylinder functions U(mu, z), V(mu, z) (Weber oracle).

Whole-interval propagation carries y, y' and gamma across knots (at a rate step the
x-velocity jumps: the K W' x term of eq. (1) is an impulse there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, TypeVar

import numpy as np
from numpy.typing import ArrayLike

RateFn = Callable[[float], float]
Real = TypeVar("Real", float, np.ndarray)

__all__ = [
    "DEFAULT_K",
    "DEFAULT_OMEGA",
    "J",
    "METHODS",
    "MODELS",
    "Trajectory",
    "RateFn",
    "eq1_rhs",
    "solve_eq1",
    "solve_eq1_piecewise",
    "rot",
    "x_to_y",
    "y_to_x",
    "kappa2",
    "q_of",
    "critical_rate",
    "seg_const",
    "taylor_substeps",
    "seg_taylor",
    "weber_params",
    "series_fundamental",
    "seg_series",
    "darwin_terms",
    "seg_darwin",
    "phi_const_mp",
    "seg_mp",
    "seg_odefun",
    "seg_pcf",
    "seg_matrix",
    "scaled_error",
    "segment_rates",
    "propagate",
    "paper_rate",
    "paper_drate",
    "paper_rate_integral",
    "l2_rel",
    "paper_reference",
    "propagate_restart",
    "darwin_exp_terms",
    "seg_darwin_exp",
]

DEFAULT_K = -0.8
DEFAULT_OMEGA = 6.0 / math.sqrt(5.0)

J = np.array([[0.0, -1.0], [1.0, 0.0]])


# ---------------------------------------------------------------------------------------------
# eq. (1) directly
# ---------------------------------------------------------------------------------------------
def eq1_rhs(t: float, s: ArrayLike, K: float, omega: float, W: RateFn, dW: RateFn) -> np.ndarray:
    """Right-hand side of eq. (1) for the state s = (x1, x2, v1, v2); W, dW callables of t."""
    x1, x2, v1, v2 = s
    w = W(t)
    dw = dW(t)
    k2 = omega * omega - w * w
    a1 = -k2 * x1 - 2.0 * K * w * v2 - K * dw * x2
    a2 = -k2 * x2 + 2.0 * K * w * v1 + K * dw * x1
    return np.array([v1, v2, a1, a2])


def solve_eq1(W: RateFn, dW: RateFn, t0: float, t1: float, s0: ArrayLike, K: float = DEFAULT_K,
              omega: float = DEFAULT_OMEGA, t_eval: ArrayLike | None = None,
              rtol: float = 1e-13, atol: float = 1e-15) -> tuple[np.ndarray, np.ndarray]:
    """Oracle: integrate eq. (1) with scipy's DOP853 for a smooth rate W(t) (derivative dW).

    Returns (t, states[4, n]) at t_eval (or the solver's own points)."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(eq1_rhs, (t0, t1), np.asarray(s0, float), method="DOP853",
                    t_eval=t_eval, rtol=rtol, atol=atol, args=(K, omega, W, dW))
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.t, sol.y


def solve_eq1_piecewise(t_knots: ArrayLike, W_knots: ArrayLike, s0: ArrayLike,
                        K: float = DEFAULT_K, omega: float = DEFAULT_OMEGA,
                        model: str = "linear", t_eval: ArrayLike | None = None,
                        rtol: float = 1e-13, atol: float = 1e-15,
                        ic: str = "model") -> tuple[np.ndarray, np.ndarray]:
    """Oracle: eq. (1) itself, integrated with DOP853 segment by segment for the B0/B1 rate.

    On each segment the rate is the model's (constant or linear); at a knot where the model
    rate jumps by dW the impulse of the K W' x term is applied to the x-velocity:
    v -> v + K*dW*J*x (eq. (1): x1'' gets -K W' x2, x2'' gets +K W' x1, so
    dv1 = -K*dW*x2, dv2 = +K*dW*x1). ``ic="model"``: s0 is the state just after t0 (in the
    model); ``ic="true"``: s0 holds at rate W_knots[0] (the true rate), i.e. a jump from W_knots[0]
    to the model's first value is applied at t0.
    Returns (t, states[4, n]) at t_eval (values after a jump at a knot)."""
    from scipy.integrate import solve_ivp

    t_knots = np.asarray(t_knots, float)
    W_knots = np.asarray(W_knots, float)
    vals = segment_rates(W_knots, model)
    s = np.array(s0, float)
    out_t, out_s = [], []
    w_prev = W_knots[0] if ic == "true" else vals[0][0]
    t_eval = None if t_eval is None else np.asarray(t_eval, float)
    for j in range(len(t_knots) - 1):
        ta, tb = t_knots[j], t_knots[j + 1]
        wa, wb = vals[j]
        jump = wa - w_prev
        s[2] += -K * jump * s[1]
        s[3] += K * jump * s[0]
        c = (wb - wa) / (tb - ta)

        def W(t, wa=wa, c=c, ta=ta):
            return wa + c * (t - ta)

        def dW(t, c=c):
            return c

        if t_eval is not None:
            last = j == len(t_knots) - 2
            sel = (t_eval >= ta) & ((t_eval < tb) | (last & (t_eval <= tb)))
            te = t_eval[sel]
        else:
            te = None
        sol = solve_ivp(eq1_rhs, (ta, tb), s, method="DOP853", t_eval=te, rtol=rtol, atol=atol,
                        args=(K, omega, W, dW), dense_output=False)
        if not sol.success:
            raise RuntimeError(sol.message)
        if te is not None:
            out_t.append(sol.t)
            out_s.append(sol.y)
        s = sol.y[:, -1].copy() if te is None else _endpoint(sol, ta, tb, s, K, omega, W, dW,
                                                              rtol, atol)
        w_prev = wb
    if t_eval is None:
        return np.array([t_knots[-1]]), s[:, None]
    return np.concatenate(out_t), np.concatenate(out_s, axis=1)


def _endpoint(sol, ta, tb, s, K, omega, W, dW, rtol, atol):
    from scipy.integrate import solve_ivp

    if sol.t.size and sol.t[-1] == tb:
        return sol.y[:, -1].copy()
    e = solve_ivp(eq1_rhs, (ta, tb), s, method="DOP853", rtol=rtol, atol=atol,
                  args=(K, omega, W, dW))
    return e.y[:, -1].copy()


# ---------------------------------------------------------------------------------------------
# change of variables
# ---------------------------------------------------------------------------------------------
def rot(gamma: float) -> np.ndarray:
    """A(gamma): rotation by 2*gamma (eq. (5))."""
    c, s = math.cos(2.0 * gamma), math.sin(2.0 * gamma)
    return np.array([[c, -s], [s, c]])


def x_to_y(x: ArrayLike, v: ArrayLike, W: float, K: float = DEFAULT_K,
           gamma: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(x, x') at rate W and phase gamma -> (y, y'). y = A^T x, y' = A^T x' - K W J y."""
    At = rot(gamma).T
    y = At @ np.asarray(x, float)
    yp = At @ np.asarray(v, float) - K * W * (J @ y)
    return y, yp


def y_to_x(y: ArrayLike, yp: ArrayLike, W: float, K: float = DEFAULT_K,
           gamma: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(y, y') -> (x, x') at rate W and phase gamma: x = A y, x' = A (y' + K W J y)."""
    A = rot(gamma)
    y = np.asarray(y, float)
    return A @ y, A @ (np.asarray(yp, float) + K * W * (J @ y))


def kappa2(K: float) -> float:
    return 1.0 - K * K


def q_of(W: Real, K: float = DEFAULT_K, omega: float = DEFAULT_OMEGA) -> Real:
    """q = w^2 - (1 - K^2) W^2 of eq. (11)."""
    return omega * omega - kappa2(K) * W * W


def critical_rate(K: float = DEFAULT_K, omega: float = DEFAULT_OMEGA) -> float:
    """Rate where q = 0 (turning point): w / sqrt(1 - K^2)."""
    return omega / math.sqrt(kappa2(K))


# ---------------------------------------------------------------------------------------------
# segment transition matrices: M @ (y(0), y'(0)) = (y(h), y'(h))
# ---------------------------------------------------------------------------------------------
def seg_const(q: float, h: float) -> np.ndarray:
    """Closed form for constant q (c = 0)."""
    if q > 0.0:
        nu = math.sqrt(q)
        c, s = math.cos(nu * h), math.sin(nu * h)
        return np.array([[c, s / nu], [-nu * s, c]])
    if q < 0.0:
        nu = math.sqrt(-q)
        c, s = math.cosh(nu * h), math.sinh(nu * h)
        return np.array([[c, s / nu], [nu * s, c]])
    return np.array([[1.0, h], [0.0, 1.0]])


def _qpoly(K, omega, W0, c):
    k2 = kappa2(K)
    return omega * omega - k2 * W0 * W0, -2.0 * k2 * W0 * c, -k2 * c * c


def _taylor_step(q0, q1, q2, d, Y, YP, tol=1e-18, nmax=200):
    """One Taylor step of length d for y'' = -(q0 + q1 t + q2 t^2) y, columns of Y/YP at once.

    Coefficients y_n of y = sum y_n t^n obey (n+2)(n+1) y_{n+2} = -(q0 y_n + q1 y_{n-1}
    + q2 y_{n-2}). Returns (y(d), y'(d)). Works on scaled coefficients a_n = y_n d^n."""
    Q0, Q1, Q2 = q0 * d * d, q1 * d ** 3, q2 * d ** 4
    a_m2 = np.zeros_like(Y)
    a_m1 = np.zeros_like(Y)
    a0 = Y.astype(float).copy()
    a1 = YP * d
    ys = a0 + a1
    yps = a1.copy()
    prev = [a_m2, a_m1, a0, a1]
    n = 0
    scale = np.maximum(np.abs(a0), np.abs(a1)).max() + 1e-300
    small = 0
    while n < nmax:
        an = prev[2]
        anm1 = prev[1]
        anm2 = prev[0]
        a_new = -(Q0 * an + Q1 * anm1 + Q2 * anm2) / ((n + 2) * (n + 1))
        ys = ys + a_new
        yps = yps + (n + 2) * a_new
        m = np.abs(a_new).max()
        scale = max(scale, np.abs(ys).max())
        prev = [prev[1], prev[2], prev[3], a_new]
        n += 1
        if m * (n + 2) <= tol * scale:
            small += 1
            if small >= 3:
                break
        else:
            small = 0
    return ys, yps / d


def _shift_q(q0, q1, q2, t):
    """Re-expand q(t0 + s) = q0 + q1 (t0+s) + q2 (t0+s)^2 around t0 = t."""
    return q0 + q1 * t + q2 * t * t, q1 + 2.0 * q2 * t, q2


def taylor_substeps(K: float, omega: float, W0: float, W1: float, h: float,
                    target: float = 0.5) -> int:
    """Number of Taylor sub-steps: each sub-step has sqrt(max|q|)*d <= target and
    (|q'| max)^(1/3) d <= target (so every series is dominated by its first terms)."""
    c = (W1 - W0) / h
    k2 = abs(kappa2(K))
    wmax = max(abs(W0), abs(W1))
    qmax = max(omega * omega, k2 * wmax * wmax, abs(omega * omega - k2 * wmax * wmax))
    dq = 2.0 * k2 * wmax * abs(c)
    lam = max(math.sqrt(qmax), dq ** (1.0 / 3.0), math.sqrt(k2 * c * c) ** 0.5)
    return max(1, int(math.ceil(lam * h / target)))


def seg_taylor(K: float, omega: float, W0: float, W1: float, h: float,
               nsub: int | None = None, tau: float | None = None) -> np.ndarray:
    """Transition matrix over [0, h] (or [0, tau]) by sub-stepped Taylor series (double)."""
    c = (W1 - W0) / h
    q0, q1, q2 = _qpoly(K, omega, W0, c)
    L = h if tau is None else tau
    if nsub is None:
        nsub = taylor_substeps(K, omega, W0, W1, h)
    n = max(1, int(math.ceil(nsub * L / h))) if L > 0 else 0
    Y = np.array([1.0, 0.0])
    YP = np.array([0.0, 1.0])
    t = 0.0
    for k in range(n):
        ta = L * k / n
        tb = L * (k + 1) / n
        a0, a1, a2 = _shift_q(q0, q1, q2, ta)
        Y, YP = _taylor_step(a0, a1, a2, tb - ta, Y, YP)
        t = tb
    del t
    return np.array([Y, YP])


def weber_params(K: float, omega: float, W0: float, c: float) -> tuple[float, float, float]:
    """z = alpha*(tau + W0/c), alpha = sqrt(2 kappa |c|), mu = -w^2/(2 kappa |c|) with kappa =
    sqrt(1-K^2): y_zz = (z^2/4 + mu) y. Valid for c != 0 and |K| < 1 (any sign of c)."""
    k2 = kappa2(K)
    if not (k2 > 0.0) or c == 0.0:
        raise ValueError("Weber form needs |K| < 1 and c != 0")
    kap = math.sqrt(k2)
    alpha = math.sqrt(2.0 * kap * abs(c))
    mu = -omega * omega / (2.0 * kap * abs(c))
    return alpha, mu, alpha * W0 / c


def series_fundamental(mu: float, z: float,
                       nterms: int = 40) -> tuple[float, float, float, float]:
    """Even/odd solutions of y'' = (z^2/4 + mu) y by the power series (25) and their
    z-derivatives: (Y1, Y1', Y2, Y2'). Coefficients a_0 = a_1 = 1 (per parity), a_{n+2} = mu a_n
    + n(n-1)/4 a_{n-2} for n >= 0 (a_{-1} = a_{-2} = 0); nterms terms per solution."""
    a = [1.0, 1.0]
    nmax = 2 * nterms + 2
    for n in range(0, nmax):
        am2 = a[n - 2] if n >= 2 else 0.0
        a.append(mu * a[n] + 0.25 * n * (n - 1) * am2)
    y1 = y1p = y2 = y2p = 0.0
    # term z^n/n! computed iteratively
    p = 1.0  # z^n / n!
    pw = [1.0]
    for n in range(1, nmax + 1):
        p = p * z / n
        pw.append(p)
    for k in range(nterms):
        n = 2 * k
        y1 += a[n] * pw[n]
        y1p += a[n + 2] * pw[n + 1]          # d/dz z^{n+2}/(n+2)! = z^{n+1}/(n+1)!
        y2 += a[n + 1] * pw[n + 1]
        y2p += a[n + 1] * pw[n]
    return y1, y1p, y2, y2p


def seg_series(K: float, omega: float, W0: float, W1: float, h: float, nterms: int = 40,
               tau: float | None = None) -> np.ndarray:
    """Paper's method: power series (25) of the Weber functions at both ends of the segment."""
    c = (W1 - W0) / h
    if c == 0.0:
        return seg_const(q_of(W0, K, omega), h if tau is None else tau)
    alpha, mu, z0 = weber_params(K, omega, W0, c)
    L = h if tau is None else tau
    z1 = z0 + alpha * L
    F0 = _fund_series(mu, z0, alpha, nterms)
    F1 = _fund_series(mu, z1, alpha, nterms)
    return F1 @ np.linalg.inv(F0)


def _fund_series(mu, z, alpha, nterms):
    y1, y1p, y2, y2p = series_fundamental(mu, z, nterms)
    return np.array([[y1, y2], [alpha * y1p, alpha * y2p]])


# Darwin (WKB) expansion in the oscillatory region |z| < 2 sqrt(|mu|) of y'' = (z^2/4+mu) y,
# mu = -m < 0: y = exp(v_r) {cos, sin}(theta + v_i), theta = zZ/4 + m asin(z/(2 sqrt m)),
# Z = sqrt(4m - z^2), v_r = -ln(Z)/2 + sum_k R_{2k}/Z^{6k}, v_i = sum_k R_{2k-1}/Z^{6k-3}.
# R_n(z) = sum_j r_{n,j} z^j m^{(n-j)/2}, derived from the Riccati equation (see cvg.md).
_DARWIN_R = {
    1: {3: -1 / 48, 1: 1 / 2},
    2: {2: -3 / 4, 0: -2},
    3: {9: -7 / 5760, 7: 7 / 320, 5: -49 / 320, 3: -31 / 12, 1: -19},
    4: {4: 153 / 8, 2: 186, 0: 80},
    5: {15: -31 / 80640, 13: 31 / 2688, 11: -403 / 2688, 9: 4433 / 4032, 7: -4433 / 896,
        5: 13643 / 80, 3: 13049 / 6, 1: 2524},
    6: {6: -6381 / 4, 4: -29862, 2: -62292, 0: -31232 / 3},
}


def darwin_terms(m: float, z: float,
                 nterms: int = 4) -> tuple[float, float, float, float, float]:
    """(v_r + ln(Z)/2 correction sum, v_i, d v_r/dz, d v_i/dz) for the first nterms terms,
    plus Z. Each term is R_n(z)/Z^{3n}; d/dz = R_n'/Z^{3n} + 3n z R_n/Z^{3n+2}."""
    Z2 = 4.0 * m - z * z
    Z = math.sqrt(Z2)
    vr = -0.5 * math.log(Z)
    dvr = 0.5 * z / Z2
    vi = 0.0
    dvi = 0.0
    for n in range(1, nterms + 1):
        R = 0.0
        dR = 0.0
        for j, r in _DARWIN_R[n].items():
            f = r * m ** ((n - j) / 2.0)
            R += f * z ** j
            if j > 0:
                dR += f * j * z ** (j - 1)
        Zn = Z ** (3 * n)
        val = R / Zn
        dval = dR / Zn + 3 * n * z * R / (Zn * Z2)
        if n % 2:
            vi += val
            dvi += dval
        else:
            vr += val
            dvr += dval
    return vr, vi, dvr, dvi, Z


def _dasin(a, b, amb):
    """asin(a) - asin(b) without cancellation (|a|, |b| < 1); amb = a - b given exactly."""
    sa, sb = math.sqrt(1.0 - a * a), math.sqrt(1.0 - b * b)
    if a * b > 0.0:
        num = amb * (a + b) / (a * sb + b * sa)
    else:
        num = a * sb - b * sa
    return math.atan2(num, sa * sb + a * b)


def seg_darwin(K: float, omega: float, W0: float, W1: float, h: float, nterms: int = 4,
               tau: float | None = None) -> np.ndarray:
    """Corrected Darwin expansion (26) at both ends; the phase difference is formed without
    cancellation; no Gamma-function normalisation (it cancels in M = F(z1) F(z0)^-1).
    Raises ValueError outside the oscillatory region (|z| >= 2 sqrt(|mu|) somewhere)."""
    c = (W1 - W0) / h
    L = h if tau is None else tau
    if c == 0.0:
        return seg_const(q_of(W0, K, omega), L)
    alpha, mu, z0 = weber_params(K, omega, W0, c)
    m = -mu
    dz = alpha * L
    z1 = z0 + dz
    lim = 2.0 * math.sqrt(m)
    if abs(z0) >= lim or abs(z1) >= lim:
        raise ValueError("Darwin expansion (26) only holds in the oscillatory region")
    vr0, vi0, dvr0, dvi0, Z0 = darwin_terms(m, z0, nterms)
    vr1, vi1, dvr1, dvi1, Z1 = darwin_terms(m, z1, nterms)
    # theta(z1) - theta(z0) = (z1 Z1 - z0 Z0)/4 + m (asin(z1/2sqrt m) - asin(z0/2sqrt m))
    zz = z1 * Z1 + z0 * Z0
    if zz != 0.0 and z0 * z1 > 0.0:
        dzZ = dz * (z1 + z0) * (4.0 * m - z1 * z1 - z0 * z0) / zz
    else:
        dzZ = z1 * Z1 - z0 * Z0
    dth = 0.25 * dzZ + m * _dasin(z1 / lim, z0 / lim, dz / lim)
    delta = dth + (vi1 - vi0)
    amp = math.exp(vr1 - vr0)
    th0 = 0.5 * Z0 + dvi0   # Theta'(z0)
    th1 = 0.5 * Z1 + dvi1
    r0, r1 = dvr0, dvr1
    cd, sd = math.cos(delta), math.sin(delta)
    M11 = amp * (cd - r0 / th0 * sd)
    M12 = amp * sd / th0
    M21 = amp / th0 * (-(r1 * r0 + th1 * th0) * sd + (r1 * th0 - th1 * r0) * cd)
    M22 = amp / th0 * (r1 * sd + th1 * cd)
    # back to tau: y_tau = alpha y_z
    return np.array([[M11, M12 / alpha], [alpha * M21, M22]])


# ---------------------------------------------------------------------------------------------
# mpmath oracles
# ---------------------------------------------------------------------------------------------
def phi_const_mp(q: float, h: float, dps: int = 40) -> np.ndarray:
    """Exact transition matrix of y'' + q y = 0 over a step h (constant q), in mpmath at `dps`
    digits, returned as floats: the constant-rate oracle (cos/sin, cosh/sinh, or q = 0)."""
    import mpmath as mp

    with mp.workdps(dps):
        q = mp.mpf(q)
        h = mp.mpf(h)
        if q > 0:
            nu = mp.sqrt(q)
            M = [[mp.cos(nu * h), mp.sin(nu * h) / nu], [-nu * mp.sin(nu * h), mp.cos(nu * h)]]
        elif q < 0:
            nu = mp.sqrt(-q)
            M = [[mp.cosh(nu * h), mp.sinh(nu * h) / nu], [nu * mp.sinh(nu * h), mp.cosh(nu * h)]]
        else:
            M = [[1, h], [0, 1]]
        return np.array([[float(v) for v in r] for r in M])


def seg_mp(K: float, omega: float, W0: float, W1: float, h: float, dps: int = 40,
           tau: float | None = None) -> np.ndarray:
    """Oracle: the Taylor recurrence in mpmath arithmetic (dps digits), sub-stepped so that
    every series converges without cancellation at that precision. Returns mpmath matrix as a
    float numpy array and keeps all intermediate work in mp."""
    import mpmath as mp

    with mp.workdps(dps):
        K_, om, w0, w1, hh = (mp.mpf(v) for v in (K, omega, W0, W1, h))
        c = (w1 - w0) / hh
        k2 = 1 - K_ * K_
        q0 = om * om - k2 * w0 * w0
        q1 = -2 * k2 * w0 * c
        q2 = -k2 * c * c
        L = hh if tau is None else mp.mpf(tau)
        nsub = taylor_substeps(K, omega, W0, W1, h, target=1.0)
        n = max(1, int(math.ceil(nsub * float(L) / float(hh))))
        Y = [mp.mpf(1), mp.mpf(0)]
        YP = [mp.mpf(0), mp.mpf(1)]
        eps = mp.mpf(10) ** (-dps - 5)
        for k in range(n):
            ta = L * k / n
            d = L / n
            a0 = q0 + q1 * ta + q2 * ta * ta
            a1 = q1 + 2 * q2 * ta
            a2 = q2
            Q0, Q1, Q2 = a0 * d * d, a1 * d ** 3, a2 * d ** 4
            newY, newYP = [], []
            for col in range(2):
                am2, am1, an, ap1 = mp.mpf(0), mp.mpf(0), Y[col], YP[col] * d
                ys = an + ap1
                yps = ap1
                seq = [am2, am1, an, ap1]
                nn = 0
                small = 0
                scale = max(abs(an), abs(ap1))
                while nn < 2000:
                    anew = -(Q0 * seq[2] + Q1 * seq[1] + Q2 * seq[0]) / ((nn + 2) * (nn + 1))
                    ys += anew
                    yps += (nn + 2) * anew
                    seq = [seq[1], seq[2], seq[3], anew]
                    nn += 1
                    scale = max(scale, abs(ys))
                    if abs(anew) * (nn + 2) <= eps * scale:
                        small += 1
                        if small >= 3:
                            break
                    else:
                        small = 0
                newY.append(ys)
                newYP.append(yps / d)
            Y, YP = newY, newYP
        return np.array([[float(Y[0]), float(Y[1])], [float(YP[0]), float(YP[1])]])


def seg_odefun(K: float, omega: float, W0: float, W1: float, h: float,
               dps: int = 30) -> np.ndarray:
    """Oracle: mpmath.odefun (Taylor-series ODE solver) on y'' + q(tau) y = 0."""
    import mpmath as mp

    with mp.workdps(dps):
        c = (mp.mpf(W1) - mp.mpf(W0)) / mp.mpf(h)
        k2 = 1 - mp.mpf(K) ** 2
        om2 = mp.mpf(omega) ** 2

        def f(t, u):
            w = mp.mpf(W0) + c * t
            return [u[1], -(om2 - k2 * w * w) * u[0]]

        cols = []
        for init in ([1, 0], [0, 1]):
            sol = mp.odefun(f, 0, [mp.mpf(init[0]), mp.mpf(init[1])])
            cols.append(sol(mp.mpf(h)))
        return np.array([[float(cols[0][0]), float(cols[1][0])],
                         [float(cols[0][1]), float(cols[1][1])]])


def seg_pcf(K: float, omega: float, W0: float, W1: float, h: float,
            dps: int = 40) -> np.ndarray:
    """Oracle: Weber functions U(mu, z), V(mu, z) of mpmath (y_zz = (z^2/4 + mu) y), derivatives
    by high-precision numerical differentiation; M = F(z1) F(z0)^-1. c != 0, |K| < 1."""
    import mpmath as mp

    with mp.workdps(dps):
        c = (mp.mpf(W1) - mp.mpf(W0)) / mp.mpf(h)
        kap = mp.sqrt(1 - mp.mpf(K) ** 2)
        alpha = mp.sqrt(2 * kap * abs(c))
        mu = -mp.mpf(omega) ** 2 / (2 * kap * abs(c))
        z0 = alpha * mp.mpf(W0) / c
        z1 = z0 + alpha * mp.mpf(h)

        def F(z):
            u = mp.pcfu(mu, z)
            v = mp.pcfv(mu, z)
            du = mp.diff(lambda s: mp.pcfu(mu, s), z)
            dv = mp.diff(lambda s: mp.pcfv(mu, s), z)
            return mp.matrix([[u, v], [alpha * du, alpha * dv]])

        M = F(z1) * mp.inverse(F(z0))
        return np.array([[float(M[0, 0]), float(M[0, 1])], [float(M[1, 0]), float(M[1, 1])]])


METHODS = ("taylor", "series", "darwin", "mp", "odefun", "pcf")


def seg_matrix(K: float, omega: float, W0: float, W1: float, h: float,
               method: str = "taylor", **kw: Any) -> np.ndarray:
    """Transition matrix of one segment [0, h] with the rate W0 -> W1 linear (B1), or constant
    when W0 == W1 (B0). method in METHODS; c == 0 always uses the closed form except for the
    mpmath oracles."""
    if h <= 0.0 or not math.isfinite(h):
        raise ValueError("segment length must be positive and finite")
    if W0 == W1 and method in ("taylor", "series", "darwin"):
        return seg_const(q_of(W0, K, omega), h)
    f = {"taylor": seg_taylor, "series": seg_series, "darwin": seg_darwin, "mp": seg_mp,
         "odefun": seg_odefun, "pcf": seg_pcf}[method]
    return f(K, omega, W0, W1, h, **kw)


def scaled_error(M: ArrayLike, Mref: ArrayLike, omega: float) -> float:
    """Error of a transition matrix relative to the solution size: max|D (M - Mref) D^-1| /
    max|D Mref D^-1| with D = diag(1, 1/omega) (state (y, y'/omega))."""
    D = np.diag([1.0, 1.0 / omega])
    Di = np.diag([1.0, omega])
    E = D @ (np.asarray(M) - np.asarray(Mref)) @ Di
    R = D @ np.asarray(Mref) @ Di
    return float(np.abs(E).max() / np.abs(R).max())


# ---------------------------------------------------------------------------------------------
# whole-interval propagation (B0 / B1)
# ---------------------------------------------------------------------------------------------
MODELS = ("step", "step-mid", "linear")


def segment_rates(W_knots: ArrayLike, model: str) -> list[tuple[float, float]]:
    """(W at segment start, W at segment end) of the model rate on every segment."""
    W = np.asarray(W_knots, float)
    if model == "step":
        return list(zip(W[:-1], W[:-1]))
    if model == "step-mid":
        m = 0.5 * (W[:-1] + W[1:])
        return list(zip(m, m))
    if model == "linear":
        return list(zip(W[:-1], W[1:]))
    raise ValueError(f"model must be one of {MODELS}")


@dataclass
class Trajectory:
    t: np.ndarray        # evaluation times
    x: np.ndarray        # (2, n) displacements
    v: np.ndarray        # (2, n) velocities (after a jump at a knot)
    gamma: np.ndarray    # (n,) phase (K/2) int W_model
    knots: np.ndarray    # (5, N+1) y1, y2, y1', y2', gamma at the knots


def propagate(t_knots: ArrayLike, W_knots: ArrayLike, x0: ArrayLike, v0: ArrayLike,
              K: float = DEFAULT_K, omega: float = DEFAULT_OMEGA, model: str = "linear",
              t_eval: ArrayLike | None = None, method: str = "taylor", ic: str = "model",
              gamma_mode: str = "model", W_true: RateFn | None = None) -> Trajectory:
    """Exact solution of eq. (1) for the B0 (model "step": left value, "step-mid": mean of the
    two knots) or B1 ("linear") rate on the knots, from (x0, v0) at t_knots[0].

    Carries y, y', gamma across the knots. ``ic="model"``: v0 is the velocity in the model at
    t0+ (y' = v0 - K W_model(t0) J x0); ``ic="true"``: v0 holds at the knot value W_knots[0]
    (the rate before any jump of the model). ``gamma_mode="model"`` uses gamma = (K/2) int of
    the model rate (the exact solution of the B0/B1 problem); ``"true"`` uses the given
    callable W_true's integral (for the error-budget study only; W_true(t) must return
    int_{t0}^t W). Returns a Trajectory evaluated at t_eval (default: the knots)."""
    t_knots = np.asarray(t_knots, float)
    if np.any(np.diff(t_knots) <= 0.0):
        raise ValueError("t must be strictly increasing")
    segs = segment_rates(W_knots, model)
    w_ic = segs[0][0] if ic == "model" else float(np.asarray(W_knots, float)[0])
    y, yp = x_to_y(x0, v0, w_ic, K)
    Y = np.array([y, yp])          # rows: y (2,), y' (2,)
    gam = 0.0
    knots = np.zeros((5, len(t_knots)))
    knots[:, 0] = [y[0], y[1], yp[0], yp[1], 0.0]
    if t_eval is None:
        t_eval = t_knots
    t_eval = np.asarray(t_eval, float)
    xs = np.zeros((2, t_eval.size))
    vs = np.zeros((2, t_eval.size))
    gs = np.zeros(t_eval.size)
    ie = 0
    nseg = len(t_knots) - 1
    for j in range(nseg):
        ta, tb = t_knots[j], t_knots[j + 1]
        h = tb - ta
        wa, wb = segs[j]
        c = (wb - wa) / h
        last = j == nseg - 1
        # dense evaluation inside [ta, tb) (and tb on the last segment): march point to point
        Yc = Y.copy()
        tc = ta
        wc = wa
        while ie < t_eval.size and (t_eval[ie] < tb or (last and t_eval[ie] <= tb)):
            te = t_eval[ie]
            if te > tc:
                M = seg_matrix(K, omega, wc, wa + c * (te - ta), te - tc, method=method)
                Yc = M @ Yc
                tc = te
                wc = wa + c * (te - ta)
            g = gam + 0.5 * K * (te - ta) * (wa + 0.5 * c * (te - ta))
            if gamma_mode == "true":
                g = 0.5 * K * W_true(te)
            x, v = y_to_x(Yc[0], Yc[1], wc, K, g)
            xs[:, ie], vs[:, ie], gs[ie] = x, v, g
            ie += 1
        M = seg_matrix(K, omega, wa, wb, h, method=method)
        Y = M @ Y
        gam += 0.5 * K * h * 0.5 * (wa + wb)
        knots[:, j + 1] = [Y[0, 0], Y[0, 1], Y[1, 0], Y[1, 1], gam]
    return Trajectory(t_eval, xs, vs, gs, knots)


# ---------------------------------------------------------------------------------------------
# the paper's experiment (Section 5)
# ---------------------------------------------------------------------------------------------
def paper_rate(t: ArrayLike) -> np.ndarray:
    return 1.0 - np.exp(-0.5 * np.asarray(t))


def paper_drate(t: ArrayLike) -> np.ndarray:
    return 0.5 * np.exp(-0.5 * np.asarray(t))


def paper_rate_integral(t: ArrayLike) -> np.ndarray:
    t = np.asarray(t, float)
    return t - 2.0 * (1.0 - np.exp(-0.5 * t))


def l2_rel(x: ArrayLike, xref: ArrayLike, t: ArrayLike) -> float:
    """sqrt(int (x - xref)^2 / int xref^2) by the composite Simpson rule on the grid t."""
    from scipy.integrate import simpson

    return math.sqrt(simpson((x - xref) ** 2, x=t) / simpson(xref ** 2, x=t))


def paper_reference(t_eval: ArrayLike, K: float = DEFAULT_K,
                    omega: float = DEFAULT_OMEGA) -> np.ndarray:
    """High-accuracy x1 of eq. (1) with the smooth rate 1 - exp(-t/2), x1(0) = 1, rest 0."""
    _, s = solve_eq1(lambda t: 1.0 - math.exp(-0.5 * t), lambda t: 0.5 * math.exp(-0.5 * t),
                     0.0, 5.0, [1.0, 0.0, 0.0, 0.0], K, omega, t_eval=t_eval)
    return s


def propagate_restart(t_knots: ArrayLike, W_knots: ArrayLike, x0: ArrayLike, v0: ArrayLike,
                      K: float = DEFAULT_K, omega: float = DEFAULT_OMEGA, model: str = "step",
                      t_eval: ArrayLike | None = None,
                      ic13: str = "correct") -> tuple[np.ndarray, np.ndarray]:
    """Variant for the error study only: restart the y-solution in x-coordinates at every knot
    (x and x' taken continuous, gamma reset), as a literal reading of "recurrent redefinition
    of the initial conditions (13)". ``ic13="correct"``: y' = x' - K W J x (derived);
    ``"printed"``: the paper's eq. (13), y_i' = x_i' - K W x_i. With a rate step this drops the
    impulse of the K W' x term (the B0 solution then does not solve eq. (1) in any sense)."""
    t_knots = np.asarray(t_knots, float)
    segs = segment_rates(W_knots, model)
    t_eval = t_knots if t_eval is None else np.asarray(t_eval, float)
    xs = np.zeros((2, t_eval.size))
    x = np.asarray(x0, float)
    v = np.asarray(v0, float)
    ie = 0
    nseg = len(t_knots) - 1

    def to_y(x, v, w):
        if ic13 == "printed":
            return x.copy(), v - K * w * x
        return x_to_y(x, v, w, K)

    def from_y(y, yp, w, g):
        return y_to_x(y, yp, w, K, g)

    for j in range(nseg):
        ta, tb = t_knots[j], t_knots[j + 1]
        wa, wb = segs[j]
        c = (wb - wa) / (tb - ta)
        y, yp = to_y(x, v, wa)
        Y = np.array([y, yp])
        last = j == nseg - 1
        while ie < t_eval.size and (t_eval[ie] < tb or (last and t_eval[ie] <= tb)):
            te = t_eval[ie]
            tau = te - ta
            if tau > 0:
                M = seg_matrix(K, omega, wa, wa + c * tau, tau)
                Yc = M @ Y
            else:
                Yc = Y
            g = 0.5 * K * tau * (wa + 0.5 * c * tau)
            xs[:, ie] = from_y(Yc[0], Yc[1], wa + c * tau, g)[0]
            ie += 1
        M = seg_matrix(K, omega, wa, wb, tb - ta)
        Yb = M @ Y
        g = 0.5 * K * (tb - ta) * 0.5 * (wa + wb)
        x, v = from_y(Yb[0], Yb[1], wb, g)
    return t_eval, xs


# Darwin (WKB) expansion in the exponential region |z| > 2 sqrt(m) (above the critical rate):
# y_+- = exp(+-U + V), U = theta~ + sum_{odd n} s_n R_n / Zt^{3n}, V = -ln(Zt)/2 +
# sum_{even n} s_n R_n / Zt^{3n}, Zt = sqrt(z^2 - 4m), theta~ = z Zt/4 - m ln(z + Zt); the same
# polynomials R_n as in the oscillatory region (analytic continuation Z = -i Zt: odd terms
# i R_n/Z^{3n} -> i^{3n+1} R_n/Zt^{3n}, even terms R_n/Z^{3n} -> i^{3n} R_n/Zt^{3n}), i.e. the signs
# s_n = (-1)^{floor(n/2)} (n = 1..6: +, -, -, +, +, -).
_DARWIN_EXP_SIGN = {1: 1.0, 2: -1.0, 3: -1.0, 4: 1.0, 5: 1.0, 6: -1.0}


def darwin_exp_terms(m: float, z: float,
                     nterms: int = 4) -> tuple[float, float, float, float, float]:
    """(V, U - theta~, V', U') at z > 2 sqrt(m)."""
    Zt2 = z * z - 4.0 * m
    Zt = math.sqrt(Zt2)
    V = -0.5 * math.log(Zt)
    dV = -0.5 * z / Zt2
    U = 0.0
    dU = 0.5 * Zt
    for n in range(1, nterms + 1):
        R = 0.0
        dR = 0.0
        for j, r in _DARWIN_R[n].items():
            f = r * m ** ((n - j) / 2.0)
            R += f * z ** j
            if j > 0:
                dR += f * j * z ** (j - 1)
        Zn = Zt ** (3 * n)
        sgn = _DARWIN_EXP_SIGN[n]
        val = sgn * R / Zn
        dval = sgn * (dR / Zn - 3 * n * z * R / (Zn * Zt2))
        if n % 2:
            U += val
            dU += dval
        else:
            V += val
            dV += dval
    return V, U, dV, dU, Zt


def seg_darwin_exp(K: float, omega: float, W0: float, W1: float, h: float,
                   nterms: int = 4, tau: float | None = None) -> np.ndarray:
    """Darwin expansion above the critical rate (exponential region), same structure as
    seg_darwin with cosh/sinh. Raises ValueError unless the whole segment has kappa|W| > w."""
    c = (W1 - W0) / h
    L = h if tau is None else tau
    if c == 0.0:
        return seg_const(q_of(W0, K, omega), L)
    alpha, mu, z0 = weber_params(K, omega, W0, c)
    m = -mu
    dz = alpha * L
    z1 = z0 + dz
    lim = 2.0 * math.sqrt(m)
    sg = 1.0
    if z0 < 0.0 and z1 < 0.0:
        # the equation is even in z: work with zeta = -z (d/dtau = -alpha d/dzeta)
        z0, z1, dz, sg = -z0, -z1, -dz, -1.0
    if not (z0 > lim and z1 > lim):
        raise ValueError("exponential-region Darwin expansion needs kappa|W| > w on the segment")
    V0, U0, dV0, dU0, Zt0 = darwin_exp_terms(m, z0, nterms)
    V1, U1, dV1, dU1, Zt1 = darwin_exp_terms(m, z1, nterms)
    # theta~(z1) - theta~(z0) without cancellation
    d2 = dz * (z1 + z0)                       # z1^2 - z0^2
    dzZ = d2 * (z1 * z1 + z0 * z0 - 4.0 * m) / (z1 * Zt1 + z0 * Zt0)
    dZt = d2 / (Zt1 + Zt0)
    dln = math.log1p((dz + dZt) / (z0 + Zt0))
    delta = 0.25 * dzZ - m * dln + (U1 - U0)
    amp = math.exp(V1 - V0)
    p, r, a, b = dU0, dV0, dU1, dV1
    ch, sh = math.cosh(delta), math.sinh(delta)
    M11 = amp * (ch - r / p * sh)
    M12 = amp * sh / p
    M21 = amp / p * ((b * p - a * r) * ch + (a * p - b * r) * sh)
    M22 = amp / p * (a * ch + b * sh)
    al = sg * alpha
    return np.array([[M11, M12 / al], [al * M21, M22]])
