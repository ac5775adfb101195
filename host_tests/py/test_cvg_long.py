"""Long horizon: 1e6 linear-rate segments of the C propagator (double) against the exact
piecewise solution computed here in extended precision (numpy longdouble, 64-bit mantissa):
per segment a centred Taylor series of y'' + q y = 0 with 40 terms (|x| sqrt|q| <= 0.75, so
the truncation is < 1e-40), the 1e6 transition matrices multiplied by pairwise reduction, and
gamma summed exactly (fsum of the hi/lo parts of each increment).

Bound: each C segment is exact to a few eps of the solution size (measured <= 3e-16 for
h*omega <= 1.5); the propagation is norm-preserving up to the small amplitude variation of the
WKB envelope (det Phi = 1, oscillatory), so the per-segment errors add at worst linearly:
1e6 * 3e-16 = 3e-10; a random walk gives ~ sqrt(1e6) * 3e-16 = 3e-13. The test asserts 1e-9
(the linear worst case with a factor 3 margin; a secular drift of even 1e-15 per segment
would exceed it) and prints the measured error (1.1e-11 when written; ~5 s, so it is in the
fast suite). The reference's own error is ~1e6 * 1e-19.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gyrosim import binding

from gyrosim.cvg import c as cb

K = -0.8
OM = 6.0 / math.sqrt(5.0)
NSEG = 1_000_000


def profile(n):
    j = np.arange(n + 1, dtype=float)
    w = 1.0 + 0.5 * np.sin(0.3 * j)
    h = (0.5 + 0.5 * (1.0 + np.sin(1.234 * j[:-1]))) / OM
    return h, w


def ref_phi_ld(h, w0, w1):
    """(N, 2, 2) longdouble transition matrices, centred Taylor, 40 terms."""
    L = np.longdouble
    h, w0, w1 = (np.asarray(v, dtype=L) for v in (h, w0, w1))
    Kl, om = L(K), L(OM)
    kap = 1 - Kl * Kl
    c = (w1 - w0) / h
    x = h / 2
    wm = (w0 + w1) / 2
    Q0 = x * x * (om * om - kap * wm * wm)
    Q1 = x ** 3 * (-2 * kap * wm * c)
    Q2 = x ** 4 * (-kap * c * c)
    out = np.empty((h.size, 2, 2), dtype=L)
    Y = {}
    for col, (a0, a1) in enumerate(((1, 0), (0, 1))):
        a = [np.full(h.size, L(a0)), np.full(h.size, L(a1))]
        for m in range(2, 41):
            s = Q0 * a[m - 2]
            if m >= 3:
                s = s + Q1 * a[m - 3]
            if m >= 4:
                s = s + Q2 * a[m - 4]
            a.append(-s / L(m * (m - 1)))
        ev = sum(a[m] for m in range(0, 41, 2))
        od = sum(a[m] for m in range(1, 41, 2))
        dev = sum(L(m) * a[m] for m in range(2, 41, 2))
        dod = sum(L(m) * a[m] for m in range(1, 41, 2))
        Y[col] = (ev + od, ev - od, dod + dev, dod - dev)  # u(+), u(-), u'(+), u'(-)
    up, um, usp, usm = Y[0]
    vp, vm, vsp, vsm = Y[1]
    P11 = up * vsm - vp * usm
    P12 = vp * um - up * vm
    P21 = usp * vsm - vsp * usm
    P22 = vsp * um - usp * vm
    out[:, 0, 0] = P11
    out[:, 0, 1] = P12 * x
    out[:, 1, 0] = P21 / x
    out[:, 1, 1] = P22
    return out


def product(M):
    """M[N-1] @ ... @ M[0] by pairwise reduction (vectorised)."""
    while M.shape[0] > 1:
        if M.shape[0] % 2:
            M = np.concatenate([M, np.eye(2, dtype=M.dtype)[None]], axis=0)
        M = np.einsum("nij,njk->nik", M[1::2], M[0::2])
    return M[0]


def test_one_million_segments_against_extended_precision():
    if not binding.available("double"):
        pytest.skip("library not built")
    h, w = profile(NSEG)
    c = cb.Cvg(K, OM).set_state(0.0, (1.0, 0.0, 0.0, 0.0), w[0])
    step = c.step_linear
    for j in range(NSEG):
        step(h[j], w[j], w[j + 1])
    xc = c.get()
    # reference
    P = product(ref_phi_ld(h, w[:-1], w[1:]))
    L = np.longdouble
    y0 = np.array([1, 0], dtype=L)
    yd0 = np.array([0, -L(K) * L(w[0])], dtype=L)  # y' = x' - K W J x
    y = P[0, 0] * y0 + P[0, 1] * yd0
    yd = P[1, 0] * y0 + P[1, 1] * yd0
    inc = (L(K) / 2) * h.astype(L) * (w[:-1].astype(L) + w[1:].astype(L)) / 2
    hi = inc.astype(float)
    lo = (inc - hi.astype(L)).astype(float)
    g = math.fsum(np.concatenate([hi, lo]))
    g = math.remainder(g, math.pi)
    cs, sn = np.cos(2 * g), np.sin(2 * g)
    W = L(w[-1])
    v1 = yd[0] - L(K) * W * y[1]
    v2 = yd[1] + L(K) * W * y[0]
    xr = np.array([cs * y[0] - sn * y[1], sn * y[0] + cs * y[1],
                   cs * v1 - sn * v2, sn * v1 + cs * v2], dtype=float)
    scale = np.array([1, 1, OM, OM])
    err = np.max(np.abs(xc - xr) / scale) / np.max(np.abs(xr) / scale)
    print(f"\n1e6 segments: max relative error {err:.3e} (bound 1e-9)")
    assert err < 1e-9
