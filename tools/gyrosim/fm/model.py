"""Reference model of the FM (frequency-split) gyroscope reduced-order model.

Written from the equations of the tapered-beam FM gyroscope paper (Zhang et al., Micromachines
2023, 14, 211): the linear 2-DOF gyroscopic model of eqs. (41)-(42), its natural frequencies
eq. (43), the matched-device split eqs. (44)-(45), the invariant-manifold decoupling of the
nonlinear model eqs. (46)-(47) (eqs. 56-60) and the multiple-scales backbone eq. (76).

This module is the independent reference for the C estimator (lib/fm.c): it evaluates the
formulas the way the paper writes them (optionally in extended precision with mpmath), checks
them against numerical eigenvalues of eq. (41) and against time simulations of eqs. (46)-(47),
and never calls the C library.

Conventions (same names as the C config): omega1, omega2 [rad/s] natural frequencies of the
drive (p) and sense (q) coordinate at rest; c1..c4 [-]; c21, c31, c22, c32 [rad^2/s^2 per unit
modal amplitude^(n-1)]. Model:

    p'' + c1 W q' + (omega1^2 + c2 W^2) p + c21 p^2 + c31 p^3 = 0
    q'' - c3 W p' + (omega2^2 + c4 W^2) q + c22 q^2 + c32 q^3 = 0

(eq. 46-47 with c11 = c1 W, c12 = c3 W and the paper's Section-6 "omega_i^2" read as the
rate-dependent stiffness k_i = omega_i^2 + c_{2i} W^2, as Appendix D defines it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, asdict
from typing import Any, Callable, Sequence

import mpmath
import numpy as np

FIELDS = ("omega1", "omega2", "c1", "c2", "c3", "c4", "c21", "c31", "c22", "c32")


@dataclass(frozen=True)
class FMModel:
    omega1: float
    omega2: float
    c1: float
    c2: float
    c3: float
    c4: float
    c21: float = 0.0
    c31: float = 0.0
    c22: float = 0.0
    c32: float = 0.0

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "FMModel":
        """Build from a config dict with the C field names (extra keys are ignored)."""
        return cls(**{k: float(d[k]) for k in FIELDS if k in d})

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    # ---- linear model, eqs. (41)-(45) ------------------------------------------------------
    def k1(self, W: float | np.ndarray) -> np.ndarray:
        return self.omega1 ** 2 + self.c2 * np.asarray(W, dtype=float) ** 2

    def k2(self, W: float | np.ndarray) -> np.ndarray:
        return self.omega2 ** 2 + self.c4 * np.asarray(W, dtype=float) ** 2

    def matrices(self, W: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M, G, K of eq. (42)."""
        M = np.eye(2)
        G = np.array([[0.0, self.c1 * W], [-self.c3 * W, 0.0]])
        K = np.diag([self.omega1 ** 2 + self.c2 * W ** 2, self.omega2 ** 2 + self.c4 * W ** 2])
        return M, G, K

    def freqs_eq43(self, W: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (43) exactly as printed (float64; vectorised). Returns (wn1, wn2).

        Suffers from cancellation for small W (the inner square root); use freqs_mp() as the
        accurate reference."""
        W = np.asarray(W, dtype=float)
        a = self.omega1 ** 2 + self.c2 * W ** 2
        b = self.omega2 ** 2 + self.c4 * W ** 2
        s = a + b + self.c1 * self.c3 * W ** 2
        inner = np.sqrt(-4.0 * a * b + s ** 2 + 0j)
        wn1 = np.sqrt(s - inner + 0j) / math.sqrt(2.0)
        wn2 = np.sqrt(s + inner + 0j) / math.sqrt(2.0)
        return wn1, wn2

    def freqs_mp(self, W: float, dps: int = 60) -> tuple[mpmath.mpf, mpmath.mpf]:
        """Eq. (43) in mpmath with ``dps`` digits (the accurate reference). Scalar W.
        Returns (wn1, wn2) as mpf (complex parts dropped only if they vanish)."""
        with mpmath.workdps(dps):
            W = mpmath.mpf(W)
            w1, w2 = mpmath.mpf(self.omega1), mpmath.mpf(self.omega2)
            a = w1 ** 2 + mpmath.mpf(self.c2) * W ** 2
            b = w2 ** 2 + mpmath.mpf(self.c4) * W ** 2
            s = a + b + mpmath.mpf(self.c1) * mpmath.mpf(self.c3) * W ** 2
            inner = mpmath.sqrt(s ** 2 - 4 * a * b)
            lo = mpmath.sqrt((s - inner) / 2)
            hi = mpmath.sqrt((s + inner) / 2)
            return lo, hi

    def split_mp(self, W: float, dps: int = 60) -> mpmath.mpf:
        lo, hi = self.freqs_mp(W, dps)
        with mpmath.workdps(dps):
            return hi - lo

    def eig_freqs(self, W: float) -> np.ndarray:
        """Natural frequencies from the numerical eigenvalues of the first-order form of
        eq. (41): x' = A x, A = [[0, I], [-K, -G]]. Returns the sorted |Im(lambda)| of the
        eigenvalue pairs (2 values); a real (divergent) pair shows up as Im = 0."""
        M, G, K = self.matrices(W)
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, G)]])
        lam = np.linalg.eigvals(A)
        im = np.sort(np.abs(lam.imag))
        return im[::2] if np.allclose(im[::2], im[1::2], rtol=1e-9, atol=1e-9 * abs(im).max())\
            else im[[0, 2]]

    def kappa(self) -> float:
        """Angular gain factor eq. (45): kappa = c1 / 2 (eq. 44: split = c1 W = 2 kappa W)."""
        return 0.5 * self.c1

    def critical_rate(self) -> float:
        """|W| where wn1 first reaches 0 (k1 = 0 or k2 = 0); inf without one."""
        cands = []
        if self.c2 < 0:
            cands.append(self.omega1 / math.sqrt(-self.c2))
        if self.c4 < 0:
            cands.append(self.omega2 / math.sqrt(-self.c4))
        return min(cands) if cands else math.inf

    def sensitivity_mp(self, W: float, dps: int = 60) -> mpmath.mpf:
        """d(wn2 - wn1)/dW: central difference of the mpmath eq. (43) with h = 1e-20 W
        (truncation ~1e-40, rounding ~1e-(dps-20-ulps lost to the cancellation))."""
        with mpmath.workdps(dps):
            W = mpmath.mpf(W)
            h = W * mpmath.mpf("1e-20") if W != 0 else mpmath.mpf("1e-20")
            return (self.split_mp(W + h, dps) - self.split_mp(W - h, dps)) / (2 * h)

    # ---- invariant-manifold decoupling, eqs. (56)-(60) -------------------------------------
    def imm(self, W: float, mode: int, dps: int = 40) -> dict[str, float]:
        """Coefficients of eqs. (56) (mode=1) / (57) (mode=2) and eq. (60), evaluated with
        c11 = c1 W, c12 = c3 W and omega_i^2 -> k_i. Note: the paper's "mode 1" (eq. 56) is
        the UPPER frequency wn2 of eq. (43), "mode 2" the lower one. W must be non-zero.
        """
        if W == 0:
            raise ValueError("the IMM formulas (56)-(57) divide by c11 = c1 W: W must be != 0")
        with mpmath.workdps(dps):
            W = mpmath.mpf(W)
            K1 = mpmath.mpf(self.omega1) ** 2 + mpmath.mpf(self.c2) * W ** 2
            K2 = mpmath.mpf(self.omega2) ** 2 + mpmath.mpf(self.c4) * W ** 2
            c11 = mpmath.mpf(self.c1) * W
            c12 = mpmath.mpf(self.c3) * W
            c21, c31 = mpmath.mpf(self.c21), mpmath.mpf(self.c31)
            c22, c32 = mpmath.mpf(self.c22), mpmath.mpf(self.c32)
            R = mpmath.sqrt(4 * K2 * c11 * c12 + (K1 - K2 + c12 * c11) ** 2)
            if mode == 1:
                a2 = (K1 - K2 + c12 * c11 - R) / (2 * K2 * c11)
                a4 = -((K1 - K2 + c12 * c11 - R) ** 2) * c22 / (4 * K2 ** 3 * c11 ** 2)
                a6 = ((-K1 + K2 - c12 * c11 + R) ** 3) * (-2 * c22 ** 2 + K2 * c32) / (
                    8 * K2 ** 5 * c11 ** 3)
                b1 = (-K1 + K2 + c12 * c11 + R) / (2 * c11)
                b3 = (-K1 + K2 - c12 * c11 + R) * c21 / (c11 * (K1 + K2 + c12 * c11 - R))
                b5 = (-K1 + K2 - c12 * c11 + R) * c31 / (c11 * (K1 + K2 + c12 * c11 - R))
            elif mode == 2:
                a2 = (K1 - K2 + c11 * c12 + R) / (2 * K2 * c11)
                a6 = -((K1 - K2 + c11 * c12 + R) ** 3) * (-2 * c22 ** 2 + K2 * c32) / (
                    8 * K2 ** 5 * c11 ** 3)
                a4 = -((K1 - K2 + c11 * c12 + R) ** 2) * c22 / (4 * K2 ** 3 * c11 ** 2)
                b1 = (-K1 + K2 + c11 * c12 - R) / (2 * c11)
                b3 = -(K1 - K2 + c11 * c12 + R) * c21 / (c11 * (K1 + K2 + c11 * c12 + R))
                b5 = -(K1 - K2 + c11 * c12 + R) * c31 / (c11 * (K1 + K2 + c11 * c12 + R))
            else:
                raise ValueError("mode must be 1 or 2")
            wn2 = K1 + c11 * b1          # eq. (60)
            e2 = c11 * b3 + c21
            e3 = c11 * b5 + c31
            return {k: float(v) for k, v in dict(a2=a2, a4=a4, a6=a6, b1=b1, b3=b3, b5=b5,
                                                 omega_n=mpmath.sqrt(wn2), e2=e2, e3=e3,
                                                 k1=K1, k2=K2).items()}

    # ---- nonlinear frequency, eq. (76) -----------------------------------------------------
    def freqs_nl(self, W: float, gamma: float, variant: str = "corrected") -> tuple[float, float]:
        """Nonlinear natural frequencies (wn1, wn2), eq. (76) with eps = 1 and the amplitude
        Gamma of the master coordinate p.

        variant="paper":     w = wn + 3 Gamma^2 (-2 e2^2 + e3 wn^2) / (8 wn^3)   (as printed)
        variant="corrected": w = wn + Gamma^2 (9 e3 wn^2 - 10 e2^2) / (24 wn^3)  (standard
                             second-order multiple scales; the printed eq. (70) has the wrong
                             second-harmonic term, see tools/docs/fm.md)
        """
        out = []
        for mode in (2, 1):  # paper's mode 2 = lower (wn1), mode 1 = upper (wn2)
            c = self.imm(W, mode)
            wn, e2, e3 = c["omega_n"], c["e2"], c["e3"]
            if variant == "paper":
                out.append(wn + 3.0 * gamma ** 2 * (-2.0 * e2 ** 2 + e3 * wn ** 2) / (8.0 * wn ** 3))
            elif variant == "corrected":
                out.append(wn + gamma ** 2 * (9.0 * e3 * wn ** 2 - 10.0 * e2 ** 2) / (24.0 * wn ** 3))
            else:
                raise ValueError("variant must be 'paper' or 'corrected'")
        return out[0], out[1]

    def freqs_eq77(self, W: float, gamma: float) -> tuple[float, float]:
        """Eq. (77) as printed (the closed form of eq. 76 'paper' variant)."""
        K1 = self.omega1 ** 2 + self.c2 * W ** 2
        K2 = self.omega2 ** 2 + self.c4 * W ** 2
        w1, w2 = math.sqrt(K1), math.sqrt(K2)
        g = self.c1 * W * self.c3 * W
        S = K1 + K2 + g
        r = math.sqrt(((w1 - w2) ** 2 + g) * ((w1 + w2) ** 2 + g))
        num = math.sqrt(2.0) * K2 ** 2 * (8.0 * K1 ** 2 + 3.0 * gamma ** 2 * (-2.0 * self.c21 ** 2 + K1 * self.c31))
        lo = num / ((S - r) ** 1.5 * (S + r) ** 2)
        hi = num / ((S - r) ** 2 * (S + r) ** 1.5)
        return lo, hi

    def freqs_nl_cubic_pair(self, W: float, gamma: float) -> tuple[float, float]:
        """First-order backbone of the COUPLED pair for the cubic terms c31, c32 (not from the
        paper): each linear mode mu = (1, mu_q) (p amplitude gamma) sees the averaged cubic
        stiffness (3/4) c31 gamma^2 on p and (3/4) c32 |mu_q|^2 gamma^2 on q, and the
        eigenvalue perturbation of the gyroscopic system gives
            dw = (3/4) gamma^2 (c31 + c32 |mu_q|^4) / Re(mu^H (2 w I - i G) mu).
        Unlike eq. (76) it splits the shift between p and q (factor ~1/2 on circular modes) and
        includes c32. Quadratic terms (c21, c22) act at second order and are not included."""
        if self.c21 != 0.0 or self.c22 != 0.0:
            raise ValueError("freqs_nl_cubic_pair covers the cubic terms only (c21 = c22 = 0)")
        M, G, K = self.matrices(W)
        out = []
        for w in (float(v) for v in self.freqs_mp(W)):
            muq = -(K[0, 0] - w * w) / (1j * w * G[0, 1]) if W != 0 else 0.0
            mu = np.array([1.0, muq])
            den = float((mu.conj() @ ((2.0 * w) * np.eye(2) - 1j * G) @ mu).real)
            num = 0.75 * gamma ** 2 * (self.c31 + self.c32 * abs(muq) ** 4)
            out.append(w + num / den)
        return out[0], out[1]

    # ---- time simulation of eqs. (46)-(47) -------------------------------------------------
    def rhs(self, W: float) -> Callable[[float, Sequence[float]], list[float]]:
        k1 = self.omega1 ** 2 + self.c2 * W ** 2
        k2 = self.omega2 ** 2 + self.c4 * W ** 2
        c11, c12 = self.c1 * W, self.c3 * W
        c21, c31, c22, c32 = self.c21, self.c31, self.c22, self.c32

        def f(t, y):
            p, dp, q, dq = y
            return [dp, -k1 * p - c11 * dq - c21 * p * p - c31 * p ** 3,
                    dq, -k2 * q + c12 * dp - c22 * q * q - c32 * q ** 3]
        return f

    def simulate(self, W: float, y0: Sequence[float] | np.ndarray, periods: float = 200.0,
                 points_per_period: int = 64,
                 rtol: float = 1e-11) -> tuple[np.ndarray, np.ndarray]:
        """Integrate eqs. (46)-(47) (scipy solve_ivp, DOP853). Returns (t, y[4, n])."""
        from scipy.integrate import solve_ivp
        wref = max(self.omega1, self.omega2)
        T = 2.0 * math.pi / wref
        t_end = periods * T
        n = int(periods * points_per_period) + 1
        t_eval = np.linspace(0.0, t_end, n)
        sol = solve_ivp(self.rhs(W), (0.0, t_end), np.asarray(y0, dtype=float), method="DOP853",
                        t_eval=t_eval, rtol=rtol, atol=rtol * 1e-3 * max(1.0, float(np.abs(y0).max())))
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol.t, sol.y

    def mode_initial_state(self, W: float, which: str, amp: float) -> np.ndarray:
        """Initial state (p, p', q, q') on the linear mode 'lo' or 'hi' with p amplitude amp
        (p = amp, p' = 0, q = 0, q' = b1 amp: the invariant manifold of eq. 58 at t = 0)."""
        c = self.imm(W, 2 if which == "lo" else 1)
        return np.array([amp, 0.0, 0.0, c["b1"] * amp])


def measure_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Angular frequency of the dominant oscillation of x(t) [rad/s], from the upward zero
    crossings of x - mean(x): crossing times are located by cubic interpolation between
    samples and fitted with a straight line t_k = t0 + k * T (least squares)."""
    x = np.asarray(x, dtype=float) - float(np.mean(x))
    idx = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    idx = idx[(idx >= 1) & (idx < len(x) - 2)]
    if len(idx) < 4:
        raise ValueError("fewer than 4 zero crossings")
    tc = np.empty(len(idx))
    for j, i in enumerate(idx):
        # cubic through 4 samples around the crossing, root by Newton from the linear guess
        ts, xs = t[i - 1:i + 3], x[i - 1:i + 3]
        c = np.polyfit(ts - t[i], xs, 3)
        dc = np.polyder(c)
        r = -x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
        for _ in range(8):
            r -= np.polyval(c, r) / np.polyval(dc, r)
        tc[j] = t[i] + r
    k = np.arange(len(tc))
    T = np.polyfit(k, tc, 1)[0]
    return 2.0 * math.pi / T


def measure_frequency_fft(t: np.ndarray, x: np.ndarray) -> float:
    """Dominant angular frequency from a Hann-windowed FFT peak with parabolic interpolation
    of the log magnitude (coarser than measure_frequency; used as a cross-check)."""
    x = np.asarray(x, dtype=float) - float(np.mean(x))
    n = len(x)
    dt = t[1] - t[0]
    X = np.abs(np.fft.rfft(x * np.hanning(n)))
    k = int(np.argmax(X[1:-1])) + 1
    a, b, c = np.log(X[k - 1]), np.log(X[k]), np.log(X[k + 1])
    d = 0.5 * (a - c) / (a - 2.0 * b + c)
    return 2.0 * math.pi * (k + d) / (n * dt)


def rate_from_freqs_ref(model: FMModel, wa: float, wb: float, dps: int = 50) -> float:
    """|W| from two frequencies by root finding on the mpmath split (reference inverse,
    independent of the closed form used in C): solves split(W) = |wa - wb| on (0, Wc)."""
    s = abs(wa - wb)
    wc = model.critical_rate()
    hi = wc * (1 - 1e-12) if math.isfinite(wc) else 10.0 * max(model.omega1, model.omega2)
    with mpmath.workdps(dps):
        f = lambda w: model.split_mp(w, dps) - s  # noqa: E731
        return float(mpmath.findroot(f, (mpmath.mpf(0), mpmath.mpf(hi)), solver="anderson"))


# ---- amplitude-dependent frequencies of the coupled pair (both modes excited) -------------
def _lmat(model: "FMModel", W: float, Om: complex) -> np.ndarray:
    """L(Om) = K - Om^2 I + i Om G of eq. (41) for x = Z exp(i Om t)."""
    _, G, K = model.matrices(W)
    return K - (Om * Om) * np.eye(2) + 1j * Om * G


def _null_right(L: np.ndarray) -> np.ndarray:
    """Unit vector mu with L mu = 0 (2x2, rank 1), from whichever row is larger."""
    c = [np.array([L[0, 1], -L[0, 0]]), np.array([L[1, 1], -L[1, 0]])]
    v = max(c, key=lambda u: float(np.linalg.norm(u)))
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else np.array([1.0, 0.0], dtype=complex)


def nl_pair_coefficients(model: FMModel, W: float) -> tuple[np.ndarray, np.ndarray]:
    """Backbone coefficients of the coupled pair by multiple scales (not from the paper).

    x = eps (A mu_a e^{i w_a t} + B mu_b e^{i w_b t} + cc) + eps^2 x2 + eps^3 x3 with unit
    right eigenvectors |mu| = 1 of L(w) = K - w^2 + i w G, so rho = 2|A| is the vector
    amplitude sqrt(P^2 + Q^2) of the mode (P, Q its p and q amplitudes). Second order: the
    quadratic terms give x2 at 2 w_a, 2 w_b, w_a + w_b, w_a - w_b and DC (solved with L(Om)
    and K). Third order: the e^{i w_a t} terms of 2 c2 (x1 o x2) and c3 x1^3 projected on the
    left eigenvector nu_a (nu^T L(w_a) = 0) against nu_a^T (2 i w_a + G) mu_a give
        dA/dt = i A (beta_aa |A|^2 + beta_ab |B|^2),  dw_a = (beta_aa rho_a^2 + beta_ab rho_b^2)/4.
    Valid away from internal resonances (2 w_a = w_b, ...) and when the split is large against
    the nonlinear coupling (the 1:1 terms A^2 conj(B) e^{i(2 w_a - w_b)t} are dropped).

    Returns (alpha, imag_residual): alpha[i, j] = d w_i / d rho_j^2 (i, j = 0 lower, 1 upper
    mode), imag_residual the imaginary parts of beta/4 (zero for a conservative model: a check).
    """
    wl, wh = (float(v) for v in model.freqs_mp(W))
    w = [wl, wh]
    c2v = np.array([model.c21, model.c22])
    c3v = np.array([model.c31, model.c32])
    _, G, K = model.matrices(W)
    mu = [_null_right(_lmat(model, W, wi)) for wi in w]
    nu = [_null_right(_lmat(model, W, wi).T) for wi in w]
    alpha = np.zeros((2, 2))
    resid = np.zeros((2, 2))
    Kinv = np.linalg.inv(K)
    for a in (0, 1):
        b = 1 - a
        ma, mb = mu[a], mu[b]
        wa, wb = w[a], w[b]
        # second-order responses (coefficient vectors of the harmonics)
        Zaa = np.linalg.solve(_lmat(model, W, 2 * wa), -c2v * ma * ma)
        Zs = np.linalg.solve(_lmat(model, W, wa + wb), -2 * c2v * ma * mb)
        Zd = np.linalg.solve(_lmat(model, W, wa - wb), -2 * c2v * ma * np.conj(mb))
        Z0a = Kinv @ (-2 * c2v * np.abs(ma) ** 2)
        Z0b = Kinv @ (-2 * c2v * np.abs(mb) ** 2)
        # third-order resonant forcing: N = A (|A|^2 Ns + |B|^2 Nc)
        Ns = 2 * c2v * (ma * Z0a + np.conj(ma) * Zaa) + 3 * c3v * np.abs(ma) ** 2 * ma
        Nc = 2 * c2v * (ma * Z0b + np.conj(mb) * Zs + mb * Zd) + 6 * c3v * np.abs(mb) ** 2 * ma
        D = nu[a] @ ((2j * wa) * ma + G @ ma)
        for j, Nv in ((a, Ns), (b, Nc)):
            beta = 1j * (nu[a] @ Nv) / D
            alpha[a, j] = beta.real / 4.0
            resid[a, j] = beta.imag / 4.0
    return alpha, resid


def freqs_nl_pair(model: FMModel, W: float, rho_lo: float, rho_hi: float) -> tuple[float, float]:
    """Amplitude-dependent natural frequencies (w_lo, w_hi) [rad/s] of eqs. (46)-(47) with both
    modes excited, vector amplitudes rho_lo, rho_hi (see nl_pair_coefficients)."""
    alpha, _ = nl_pair_coefficients(model, W)
    wl, wh = (float(v) for v in model.freqs_mp(W))
    r2 = np.array([rho_lo ** 2, rho_hi ** 2])
    d = alpha @ r2
    return wl + float(d[0]), wh + float(d[1])


def pair_initial_state(model: FMModel, W: float, rho_lo: float, rho_hi: float,
                       phase_hi: float = 0.0) -> np.ndarray:
    """(p, p', q, q') at t = 0 on the two linear modes with vector amplitudes rho_lo, rho_hi
    (the upper mode started at phase phase_hi)."""
    wl, wh = (float(v) for v in model.freqs_mp(W))
    y = np.zeros(4)
    for wi, rho, ph in ((wl, rho_lo, 0.0), (wh, rho_hi, phase_hi)):
        mu = _null_right(_lmat(model, W, wi))
        z = rho * mu * np.exp(1j * ph)
        y += np.array([z[0].real, (1j * wi * z[0]).real, z[1].real, (1j * wi * z[1]).real])
    return y


def modal_signals(model: FMModel, W: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-mode signals from a simulated state history y[4, n]: s_lo nulls the linear upper
    mode and s_hi the lower one (a combination of p, p', q, q' orthogonal, for the linear
    model, to the other mode's motion)."""
    wl, wh = (float(v) for v in model.freqs_mp(W))
    out = []
    for w_other in (wh, wl):
        mu = _null_right(_lmat(model, W, w_other))
        # other mode: (p, p', q, q') = Re(z (mu_p, i w mu_p, mu_q, i w mu_q) e^{iwt});
        # the real linear functional l . state vanishes for every z iff l . v = 0 for the
        # complex vector v: two real equations, four unknowns -> pick l in the null space.
        v = np.array([mu[0], 1j * w_other * mu[0], mu[1], 1j * w_other * mu[1]])
        Amat = np.vstack([v.real, v.imag])
        _, _, Vt = np.linalg.svd(Amat)
        # of the 2-D null space take the direction that keeps the most of this mode's p
        l1, l2 = Vt[2], Vt[3]
        l = l1 if abs(l1[0]) + abs(l1[2]) >= abs(l2[0]) + abs(l2[2]) else l2
        out.append(l @ y)
    return out[0], out[1]


def backbone_check(model: FMModel, W: float, rho_lo: float, rho_hi: float,
                   periods: float = 400.0, points_per_period: int = 32,
                   phase_hi: float = 0.3) -> dict[str, float]:
    """Time simulation of eqs. (46)-(47) started on both linear modes (vector amplitudes
    rho_lo, rho_hi) against freqs_nl_pair: each mode's frequency from the zero crossings of
    its modal signal (modal_signals). Returns the linear, simulated and predicted shifts
    [rad/s] and their ratios."""
    y0 = pair_initial_state(model, W, rho_lo, rho_hi, phase_hi)
    t, y = model.simulate(W, y0, periods=periods, points_per_period=points_per_period,
                          rtol=1e-12)
    s_lo, s_hi = modal_signals(model, W, y)
    wl, wh = (float(v) for v in model.freqs_mp(W))
    pl, ph = freqs_nl_pair(model, W, rho_lo, rho_hi)
    out = {"W": W, "rho_lo": rho_lo, "rho_hi": rho_hi, "w_lo": wl, "w_hi": wh}
    out["sim_lo"] = measure_frequency(t, s_lo) - wl
    out["sim_hi"] = measure_frequency(t, s_hi) - wh
    out["pred_lo"], out["pred_hi"] = pl - wl, ph - wh
    out["ratio_lo"] = out["sim_lo"] / out["pred_lo"] if out["pred_lo"] else math.nan
    out["ratio_hi"] = out["sim_hi"] / out["pred_hi"] if out["pred_hi"] else math.nan
    return out


def scaled_model(cfg: dict[str, Any]) -> tuple[FMModel, float]:
    """The model in time units of 1/omega1 (frequencies / s, c21..c32 / s^2): the same
    dynamics, cheaper to simulate. Returns (model, s) with s = omega1 [rad/s]."""
    s = float(cfg["omega1"])
    d = {k: float(cfg[k]) for k in FIELDS if k in cfg}
    for k in ("omega1", "omega2"):
        d[k] /= s
    for k in ("c21", "c31", "c22", "c32"):
        if k in d:
            d[k] /= s * s
    return FMModel(**d), s
