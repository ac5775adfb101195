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
