"""The binding of the C CVG ring propagator (include/gyrokit/cvg.h), through cffi.

Layouts, prototypes, enums and status codes come from the public headers
(:func:`gyrosim.binding.load`); nothing here restates them. The reference model is
:mod:`gyrosim.cvg.model`, which never calls this. Every entry point takes
``real="double"|"float"`` (the library build to use) and plain Python floats / numpy arrays;
C errors raise :class:`gyrosim.binding.GkError` (``.status`` holds the gk_status code).

API (times and rates dimensionless, K the coupling factor, omega the natural frequency; K and
omega default to ``gk_cvg_config_default()``: K = -0.8, omega = 6/sqrt(5)):

``Cvg(K=None, omega=None, real=...)``
    One C instance, initialised from the configuration only (state x = 0 at t = 0, rate 0).
    ``.set_state(t0, x0, w0)``, ``.reset()``, ``.step(h, w)``, ``.step_linear(h, w0, w1)``,
    ``.get()``, ``.get_after(w_next)``, ``.eval(tau)``,
    ``.rotating() -> (y1, y2, y1', y2', gamma)``, ``.time()``,
    ``.wave(frame="comoving"|"pickoff", nu=0) -> dict(E,Q,R,S,theta,amp,quad)``,
    ``.info() -> (method, substeps)``, ``.phi(h, w0, w1) -> (P, method, substeps)``,
    ``.config -> (K, omega)`` as stored (rounded to the real type).

``phi(h, w0, w1, K=None, omega=None, real=...) -> (P, method, substeps)``
    2x2 transition matrix P (numpy) of y'' + q(t) y = 0, q = omega^2 - (1-K^2) W^2, on [0, h]
    with W linear from w0 to w1 (w0 == w1: constant rate), acting on (y, y'). ``method`` is
    one of "trig", "hyp", "series", "taylor", "wkb", "hybrid" (the gk_cvg_method names),
    ``substeps`` the Taylor count.

``wave_of(x, nu, real=...) -> dict``
    Lynch's parameters of x = (x1, x2, v1, v2) with the normalising frequency nu.

``segment(K, omega, h, W0, W1, x0, w_init=None, real=...) -> x``
    One segment of eq. (1) from x0 = (x1, x2, v1, v2) at t = 0, where the velocity v in x0 is
    the one at the rate ``w_init`` (default W0, i.e. no rate step at t = 0), rate linear
    W0 -> W1 on [0, h]. Returns x at t = h with the velocity at the rate W1 (left limit).

``propagate(t, w, x0=(1,0,0,0), K=None, omega=None, method="linear", t_out=None, real=...)``
    Knots t[0..N] (strictly increasing, any spacing), rates w[0..N]. method "linear" (B1:
    W linear between knots), "step" (B0 with w[j] on [t_j, t_{j+1})) or "step-mid"
    (B0 with (w[j]+w[j+1])/2). x0 is the state at t[0] with the velocity at the rate of the
    first segment at t[0]. Returns an (M, 4) array of x1, x2, v1, v2 at the knots
    (t_out=None, M = N+1) or at the times t_out (each in [t0, tN], evaluated inside the
    segment without extra propagation). Where the velocity jumps at a knot (step methods) the
    value AFTER the jump is returned (at t_N: the left value, there is no next segment).
    This is exactly what the CLI ``gyrokit cvg`` prints.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from gyrosim import binding
from gyrosim.binding import GkError

__all__ = ["Cvg", "GkError", "FRAMES", "method_name", "phi", "wave_of", "segment", "propagate"]

#: frame argument of :meth:`Cvg.wave` -> gk_cvg_wave_frame enumerator name
FRAMES = {"pickoff": "GK_CVG_WAVE_PICKOFF", "comoving": "GK_CVG_WAVE_COMOVING"}
_WAVE_FIELDS = ("E", "Q", "R", "S", "theta", "amp", "quad")


def method_name(code: int, real: str = "double") -> str:
    """"trig", "hyp", ... for a gk_cvg_method value (the enumerator name without GK_CVG_M_)."""
    ffi, _ = binding.load(real)
    name = ffi.typeof("gk_cvg_method").elements.get(int(code))
    return name[len("GK_CVG_M_"):].lower() if name else str(int(code))


def _config(ffi: Any, lib: Any, real: str, K: float | None, omega: float | None) -> Any:
    cfg = ffi.new("gk_cvg_config *")
    binding.check(lib.gk_cvg_config_default(cfg), "gk_cvg_config_default", real)
    if K is not None:
        cfg.K = float(K)
    if omega is not None:
        cfg.omega = float(omega)
    return cfg


def _wave_dict(w: Any) -> dict[str, float]:
    return {n: float(getattr(w, n)) for n in _WAVE_FIELDS}


class Cvg:
    """One C gk_cvg instance (storage allocated by cffi with the header's layout)."""

    def __init__(self, K: float | None = None, omega: float | None = None,
                 real: str = "double"):
        self.real = real
        self._ffi, self._lib = binding.load(real)
        self._s = self._ffi.new("gk_cvg *")
        cfg = _config(self._ffi, self._lib, real, K, omega)
        binding.check(self._lib.gk_cvg_init(self._s, cfg), "gk_cvg_init", real)
        self.config = (float(cfg.K), float(cfg.omega))

    def _call(self, name: str, *args: Any) -> None:
        binding.check(getattr(self._lib, name)(self._s, *args), name, self.real)

    def set_state(self, t0: float, x0: Sequence[float], w0: float) -> "Cvg":
        xs = self._ffi.new("gk_real[4]", [float(v) for v in x0])
        self._call("gk_cvg_set_state", float(t0), xs, float(w0))
        return self

    def reset(self) -> None:
        self._call("gk_cvg_reset")

    def step(self, h: float, w: float) -> None:
        self._call("gk_cvg_step", float(h), float(w))

    def step_linear(self, h: float, w0: float, w1: float) -> None:
        self._call("gk_cvg_step_linear", float(h), float(w0), float(w1))

    def _x4(self, name: str, *args: Any) -> np.ndarray:
        out = self._ffi.new("gk_real[4]")
        self._call(name, *args, out)
        return np.array(list(out), dtype=float)

    def get(self) -> np.ndarray:
        return self._x4("gk_cvg_get")

    def get_after(self, w_next: float) -> np.ndarray:
        return self._x4("gk_cvg_get_after", float(w_next))

    def eval(self, tau: float) -> np.ndarray:
        return self._x4("gk_cvg_eval", float(tau))

    def rotating(self) -> tuple[float, float, float, float, float]:
        yy = self._ffi.new("gk_real[4]")
        g = self._ffi.new("gk_real *")
        self._call("gk_cvg_get_rotating", yy, g)
        return (float(yy[0]), float(yy[1]), float(yy[2]), float(yy[3]), float(g[0]))

    def time(self) -> float:
        t = self._ffi.new("gk_real *")
        self._call("gk_cvg_time", t)
        return float(t[0])

    def wave(self, frame: str = "comoving", nu: float = 0.0) -> dict[str, float]:
        w = self._ffi.new("gk_cvg_wave *")
        self._call("gk_cvg_wave_params", getattr(self._lib, FRAMES[frame]), float(nu), w)
        return _wave_dict(w)

    def info(self) -> tuple[str, int]:
        i = self._ffi.new("gk_cvg_info *")
        self._call("gk_cvg_last_info", i)
        return method_name(i.method, self.real), int(i.substeps)

    def phi(self, h: float, w0: float, w1: float) -> tuple[np.ndarray, str, int]:
        out = self._ffi.new("gk_real[4]")
        info = self._ffi.new("gk_cvg_info *")
        self._call("gk_cvg_phi", float(h), float(w0), float(w1), out, info)
        P = np.array(list(out), dtype=float).reshape(2, 2)
        return P, method_name(info.method, self.real), int(info.substeps)


def phi(h: float, w0: float, w1: float, K: float | None = None, omega: float | None = None,
        real: str = "double") -> tuple[np.ndarray, str, int]:
    return Cvg(K, omega, real).phi(h, w0, w1)


def wave_of(x: Sequence[float], nu: float, real: str = "double") -> dict[str, float]:
    ffi, lib = binding.load(real)
    xs = ffi.new("gk_real[4]", [float(v) for v in x])
    w = ffi.new("gk_cvg_wave *")
    binding.check(lib.gk_cvg_wave_of(xs, float(nu), w), "gk_cvg_wave_of", real)
    return _wave_dict(w)


def segment(K: float, omega: float, h: float, W0: float, W1: float, x0: Sequence[float],
            w_init: float | None = None, real: str = "double") -> np.ndarray:
    c = Cvg(K, omega, real).set_state(0.0, x0, W0 if w_init is None else w_init)
    c.step_linear(h, W0, W1)
    return c.get()


def _seg_rates(w: Any, method: str) -> tuple[np.ndarray, np.ndarray]:
    w = np.asarray(w, dtype=float)
    if method == "linear":
        return w[:-1], w[1:]
    if method == "step":
        return w[:-1], w[:-1]
    if method == "step-mid":
        m = 0.5 * (w[:-1] + w[1:])
        return m, m
    raise ValueError(f"method must be linear, step or step-mid, not {method!r}")


def propagate(t: Any, w: Any, x0: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
              K: float | None = None, omega: float | None = None, method: str = "linear",
              t_out: Any = None, real: str = "double") -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t must hold at least two strictly increasing knots")
    a, b = _seg_rates(w, method)
    n = t.size - 1
    c = Cvg(K, omega, real).set_state(t[0], x0, a[0])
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
