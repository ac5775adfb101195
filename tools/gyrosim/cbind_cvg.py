"""ctypes wrappers of the C CVG ring propagator (include/gyrokit/cvg.h).

Test/benchmark plumbing only: the reference model is :mod:`gyrosim.cvg`, which never calls this.
Every function takes ``real="double"|"float"`` (the library build to use) and plain Python
floats / numpy arrays; C errors raise :class:`GkError` (``.status`` holds the gk_status code).

API (all times/rates dimensionless, K the coupling factor, omega the natural frequency;
defaults K = -0.8, omega = 6/sqrt(5)):

``phi(h, w0, w1, K=..., omega=..., real=...) -> (P, method, substeps)``
    2x2 transition matrix P (numpy) of y'' + q(t) y = 0, q = omega^2 - (1-K^2) W^2, on [0, h]
    with W linear from w0 to w1 (w0 == w1: constant rate), acting on (y, y'). ``method`` is
    one of METHODS ("trig", "hyp", "series", "taylor", "wkb"), ``substeps`` the Taylor count.

``segment(K, omega, h, W0, W1, x0, w_init=None, real=...) -> x``
    One segment of eq. (1) from x0 = (x1, x2, v1, v2) at t = 0, where the velocity v in x0 is
    the one at the rate ``w_init`` (default W0, i.e. no rate step at t = 0), rate linear
    W0 -> W1 on [0, h]. Returns x at t = h with the velocity at the rate W1 (left limit).

``propagate(t, w, x0=(1,0,0,0), K=..., omega=..., method="linear", t_out=None, real=...)``
    Knots t[0..N] (strictly increasing, any spacing), rates w[0..N]. method "linear" (B1:
    W linear between knots), "step" (B0 with w[j] on [t_j, t_{j+1})) or "step-mid"
    (B0 with (w[j]+w[j+1])/2). x0 is the state at t[0] with the velocity at the rate of the
    first segment at t[0]. Returns an (M, 4) array of x1, x2, v1, v2 at the knots
    (t_out=None, M = N+1) or at the times t_out (each in [t0, tN], evaluated inside the
    segment without extra propagation). Where the velocity jumps at a knot (step methods) the
    value AFTER the jump is returned (at t_N: the left value, there is no next segment).
    This is exactly what the CLI ``gyrokit cvg`` prints.

``Cvg(K, omega, t0, x0, w0, real)``
    One C instance: ``.step(h, w)``, ``.step_linear(h, w0, w1)``, ``.get()``,
    ``.get_after(w_next)``, ``.eval(tau)``, ``.rotating() -> (y1, y2, y1', y2', gamma)``,
    ``.time()``, ``.wave(frame="comoving"|"pickoff", nu=0) -> dict(E,Q,R,S,theta,amp,quad)``,
    ``.info() -> (method, substeps)``.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np

from gyrosim import binding
from gyrosim.binding import (  # noqa: F401  (re-exported status codes)
    GK_OK, GK_E_NULL, GK_E_INVALID, GK_E_RANGE, GK_E_CONFIG, GK_E_NOT_INIT, GK_E_OVERFLOW,
)


DEFAULT_K = -0.8
DEFAULT_OMEGA = 6.0 / math.sqrt(5.0)
METHODS = {0: "none", 1: "trig", 2: "hyp", 3: "series", 4: "taylor", 5: "wkb"}
FRAMES = {"pickoff": 0, "comoving": 1}

# upper bound of sizeof(gk_cvg) (about 200 bytes in double); uint64 storage keeps 8-byte alignment
_INSTANCE_WORDS = 128


class GkError(RuntimeError):
    """A C call returned an error status."""

    def __init__(self, status: int, what: str, real: str = "double"):
        self.status = int(status)
        super().__init__(f"{what}: {binding.status_str(status, real)} ({status})")


_TYPES: dict = {}


def _types(real: str):
    if real in _TYPES:
        return _TYPES[real]
    R = binding.real_ctype(real)

    class Config(ctypes.Structure):
        _fields_ = [("K", R), ("omega", R)]

    class Info(ctypes.Structure):
        _fields_ = [("method", ctypes.c_uint), ("substeps", ctypes.c_uint)]

    class Wave(ctypes.Structure):
        _fields_ = [(n, R) for n in ("E", "Q", "R", "S", "theta", "amp", "quad")]

    lib = binding.load_ctypes(real)
    P = ctypes.c_void_p
    PR = ctypes.POINTER(R)
    lib.gk_cvg_config_default.argtypes = [ctypes.POINTER(Config)]
    lib.gk_cvg_init.argtypes = [P, ctypes.POINTER(Config), R, PR, R]
    lib.gk_cvg_step.argtypes = [P, R, R]
    lib.gk_cvg_step_linear.argtypes = [P, R, R, R]
    lib.gk_cvg_get.argtypes = [P, PR]
    lib.gk_cvg_get_after.argtypes = [P, R, PR]
    lib.gk_cvg_eval.argtypes = [P, R, PR]
    lib.gk_cvg_get_rotating.argtypes = [P, PR, PR]
    lib.gk_cvg_time.argtypes = [P, PR]
    lib.gk_cvg_wave_params.argtypes = [P, ctypes.c_int, R, ctypes.POINTER(Wave)]
    lib.gk_cvg_phi.argtypes = [ctypes.POINTER(Config), R, R, R, PR, ctypes.POINTER(Info)]
    lib.gk_cvg_last_info.argtypes = [P, ctypes.POINTER(Info)]
    for name in ("gk_cvg_config_default", "gk_cvg_init", "gk_cvg_step", "gk_cvg_step_linear",
                 "gk_cvg_get", "gk_cvg_get_after", "gk_cvg_eval", "gk_cvg_get_rotating",
                 "gk_cvg_time", "gk_cvg_wave_params", "gk_cvg_phi", "gk_cvg_last_info"):
        getattr(lib, name).restype = ctypes.c_int
    _TYPES[real] = (lib, R, Config, Info, Wave)
    return _TYPES[real]


def _check(st: int, what: str, real: str) -> None:
    if st != GK_OK:
        raise GkError(st, what, real)


class Cvg:
    """One C gk_cvg instance (caller-owned storage held by this object)."""

    def __init__(self, K=DEFAULT_K, omega=DEFAULT_OMEGA, t0=0.0, x0=(1.0, 0.0, 0.0, 0.0),
                 w0=0.0, real: str = "double"):
        self.real = real
        self._lib, self._R, Config, self._Info, self._Wave = _types(real)
        self._buf = (ctypes.c_uint64 * _INSTANCE_WORDS)()
        self._p = ctypes.cast(self._buf, ctypes.c_void_p)
        cfg = Config(float(K), float(omega))
        xs = (self._R * 4)(*[float(v) for v in x0])
        _check(self._lib.gk_cvg_init(self._p, ctypes.byref(cfg), float(t0), xs, float(w0)),
               "gk_cvg_init", real)

    def step(self, h, w):
        _check(self._lib.gk_cvg_step(self._p, float(h), float(w)), "gk_cvg_step", self.real)

    def step_linear(self, h, w0, w1):
        _check(self._lib.gk_cvg_step_linear(self._p, float(h), float(w0), float(w1)),
               "gk_cvg_step_linear", self.real)

    def _x4(self, fn, *args):
        out = (self._R * 4)()
        _check(fn(self._p, *args, out), fn.__name__, self.real)
        return np.array(out[:], dtype=float)

    def get(self):
        return self._x4(self._lib.gk_cvg_get)

    def get_after(self, w_next):
        return self._x4(self._lib.gk_cvg_get_after, float(w_next))

    def eval(self, tau):
        return self._x4(self._lib.gk_cvg_eval, float(tau))

    def rotating(self):
        yy = (self._R * 4)()
        g = self._R()
        _check(self._lib.gk_cvg_get_rotating(self._p, yy, ctypes.byref(g)),
               "gk_cvg_get_rotating", self.real)
        return (*[float(v) for v in yy], float(g.value))

    def time(self):
        t = self._R()
        _check(self._lib.gk_cvg_time(self._p, ctypes.byref(t)), "gk_cvg_time", self.real)
        return float(t.value)

    def wave(self, frame: str = "comoving", nu: float = 0.0) -> dict:
        w = self._Wave()
        _check(self._lib.gk_cvg_wave_params(self._p, FRAMES[frame], float(nu), ctypes.byref(w)),
               "gk_cvg_wave_params", self.real)
        return {n: float(getattr(w, n)) for n, _ in self._Wave._fields_}

    def info(self):
        i = self._Info()
        _check(self._lib.gk_cvg_last_info(self._p, ctypes.byref(i)), "gk_cvg_last_info",
               self.real)
        return METHODS.get(i.method, str(i.method)), int(i.substeps)


def phi(h, w0, w1, K=DEFAULT_K, omega=DEFAULT_OMEGA, real: str = "double"):
    lib, R, Config, Info, _ = _types(real)
    cfg = Config(float(K), float(omega))
    out = (R * 4)()
    info = Info()
    _check(lib.gk_cvg_phi(ctypes.byref(cfg), float(h), float(w0), float(w1), out,
                          ctypes.byref(info)), "gk_cvg_phi", real)
    P = np.array(out[:], dtype=float).reshape(2, 2)
    return P, METHODS.get(info.method, str(info.method)), int(info.substeps)


def segment(K, omega, h, W0, W1, x0, w_init=None, real: str = "double"):
    c = Cvg(K, omega, 0.0, x0, W0 if w_init is None else w_init, real)
    c.step_linear(h, W0, W1)
    return c.get()


def _seg_rates(w, method):
    w = np.asarray(w, dtype=float)
    if method == "linear":
        return w[:-1], w[1:]
    if method == "step":
        return w[:-1], w[:-1]
    if method == "step-mid":
        m = 0.5 * (w[:-1] + w[1:])
        return m, m
    raise ValueError(f"method must be linear, step or step-mid, not {method!r}")


def propagate(t, w, x0=(1.0, 0.0, 0.0, 0.0), K=DEFAULT_K, omega=DEFAULT_OMEGA,
              method: str = "linear", t_out=None, real: str = "double"):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t must hold at least two strictly increasing knots")
    a, b = _seg_rates(w, method)
    n = t.size - 1
    c = Cvg(K, omega, t[0], x0, a[0], real)
    if t_out is None:
        out = np.empty((n + 1, 4))
        out[0] = c.get()
        for j in range(n):
            c.step_linear(t[j + 1] - t[j], a[j], b[j])
            out[j + 1] = c.get_after(a[j + 1]) if j + 1 < n else c.get()
        return out
    t_out = np.asarray(t_out, dtype=float)
    if t_out.size and (t_out.min() < t[0] or t_out.max() > t[-1]):
        raise ValueError("t_out must lie in [t0, tN]")
    out = np.empty((t_out.size, 4))
    seg = np.clip(np.searchsorted(t, t_out, side="right") - 1, 0, n - 1)
    for j in range(n):
        c.step_linear(t[j + 1] - t[j], a[j], b[j])
        for k in np.nonzero(seg == j)[0]:
            out[k] = c.eval(min(t_out[k] - t[j], t[j + 1] - t[j]))
    return out
