"""The one binding of the C TFG demodulator and capacitance linearisation (include/gyrokit/tfg.h).

Layouts, prototypes and status codes come from the public headers (cffi, :mod:`gyrosim.binding`);
nothing here is laid out by hand. Used by the tests, the CAN bridge, the plots and the benches;
the reference model :mod:`gyrosim.tfg.model` never calls it.

* :class:`CDemod` - one ``gk_tfg_demod`` instance: block (internal or external reference),
  single-sample, settling, response queries.
* :func:`c_demod` - the call shape of :func:`gyrosim.tfg.model.reference_demod`.
* :class:`CCap` - one ``gk_tfg_cap`` instance; :func:`c_cap_invert`, :func:`c_cap_forward`,
  :func:`c_cap_gain`, :func:`c_cap_linearize`, :func:`c_cap_status` on a configuration.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from gyrosim import binding
from gyrosim.binding import GkError

__all__ = ["CDemod", "CCap", "alias_check", "demod_config", "GkError", "c_demod", "c_cap_invert", "c_cap_forward", "c_cap_gain",
           "c_cap_linearize", "c_cap_status", "status", "load"]


def load(real: str = "double", lib_path: str | Path | None = None) -> tuple[Any, Any]:
    """``(ffi, lib)`` of the default build of ``real``, or of the build at ``lib_path``."""
    return binding.load(real, lib_path)


def status(name: str, real: str = "double") -> int:
    """The value of the gk_status code ``name`` (e.g. ``"GK_E_CONFIG"``), from the header."""
    return binding.status_codes(real)[name]


def _check(st: int, what: str, real: str) -> int:
    return binding.check(st, what, real)


def demod_config(fs: float, f0: float, phase_rad: float = 0.0, cutoff_hz: float = 100.0,
                 order: int = 4, decim: int = 1, scale: float = 1.0, real: str = "double",
                 lib_path: str | Path | None = None, settle_tol: float | None = None,
                 input_bw_hz: float = 0.0, alias_floor_db: float | None = None) -> Any:
    """A ``gk_tfg_demod_config *`` from the defaults with the given fields overridden."""
    ffi, lib = load(real, lib_path)
    cfg = ffi.new("gk_tfg_demod_config *")
    _check(lib.gk_tfg_demod_config_default(cfg), "gk_tfg_demod_config_default", real)
    cfg.fs_hz, cfg.f0_hz, cfg.phase_rad = fs, f0, phase_rad
    cfg.cutoff_hz, cfg.order, cfg.decim, cfg.scale = cutoff_hz, int(order), int(decim), scale
    if settle_tol is not None:
        cfg.settle_tol = settle_tol
    cfg.input_bw_hz = input_bw_hz
    if alias_floor_db is not None:
        cfg.alias_floor_db = alias_floor_db
    return cfg


def alias_check(fs: float, f0: float, cutoff_hz: float = 100.0, order: int = 4, decim: int = 1,
                real: str = "double", **fields: Any) -> tuple[int, float]:
    """``(status, attenuation_db)`` of :c:func:`gk_tfg_demod_alias_check` for a configuration
    (status GK_OK when init would accept it; the figure NaN when it cannot be computed)."""
    ffi, lib = load(real, fields.get("lib_path"))
    cfg = demod_config(fs, f0, cutoff_hz=cutoff_hz, order=order, decim=decim, real=real, **fields)
    out = ffi.new("gk_real *")
    st = int(lib.gk_tfg_demod_alias_check(cfg, out))
    return st, float(out[0])


class CDemod:
    """A C ``gk_tfg_demod`` instance. ``init_status`` holds the init result; the methods raise
    :class:`GkError` on an error status unless documented otherwise (warnings such as
    GK_W_NOT_SETTLED are returned, not raised)."""

    def __init__(self, fs: float, f0: float, phase_rad: float = 0.0, cutoff_hz: float = 100.0,
                 order: int = 4, decim: int = 1, scale: float = 1.0, real: str = "double",
                 lib_path: str | Path | None = None, settle_tol: float | None = None,
                 input_bw_hz: float = 0.0, alias_floor_db: float | None = None,
                 table: bool = False):
        """``table=True``: give the instance the work buffer the table path needs (when the
        phase has a period, see ``gk_tfg_demod_work_len``; else the NCO path runs)."""
        self.real = real
        self.ffi, self.lib = load(real, lib_path)
        cfg = demod_config(fs, f0, phase_rad, cutoff_hz, order, decim, scale, real, lib_path,
                           settle_tol, input_bw_hz, alias_floor_db)
        self.work = None
        if table:
            need = self.ffi.new("size_t *")
            if self.lib.gk_tfg_demod_work_len(cfg, need) == self.lib.GK_OK and need[0] > 0:
                self.work = self.ffi.new("gk_real[]", int(need[0]))
                cfg.work, cfg.work_len = self.work, int(need[0])
        self.cfg = cfg
        self.decim = int(decim)
        self.inst = self.ffi.new("gk_tfg_demod *")
        self.init_status = int(self.lib.gk_tfg_demod_init(self.inst, cfg))
        self.last_status = self.init_status
        self.settled_from = 0

    def ok(self) -> "CDemod":
        _check(self.init_status, "gk_tfg_demod_init", self.real)
        return self

    def reset(self) -> None:
        _check(self.lib.gk_tfg_demod_reset(self.inst), "gk_tfg_demod_reset", self.real)

    def settling(self) -> int:
        """Outputs flagged GK_W_NOT_SETTLED after init/reset (gk_tfg_demod_settling)."""
        k = self.ffi.new("uint32_t *")
        _check(self.lib.gk_tfg_demod_settling(self.inst, k), "gk_tfg_demod_settling", self.real)
        return int(k[0])

    def output_rate(self) -> float:
        f = self.ffi.new("gk_real *")
        _check(self.lib.gk_tfg_demod_output_rate(self.inst, f), "gk_tfg_demod_output_rate", self.real)
        return float(f[0])

    def process_out(self, x, ri=None, rq=None) -> tuple[int, np.ndarray, np.ndarray, int, int]:
        """Returns (status, rate, quad, n_used, settled_from); rate/quad hold the outputs
        produced (float64), settled_from is the index of the first settled one."""
        dt = binding.real_dtype(self.real)
        x = np.ascontiguousarray(x, dtype=dt)
        n = x.size
        cap = n // self.decim + 2
        rate = np.empty(cap, dtype=dt)
        quad = np.empty(cap, dtype=dt)
        ffi = self.ffi
        out = ffi.new("gk_tfg_demod_out *")
        out.rate = ffi.cast("gk_real *", ffi.from_buffer(rate))
        out.quad = ffi.cast("gk_real *", ffi.from_buffer(quad))
        out.cap = cap
        px = ffi.cast("gk_real *", ffi.from_buffer(x))
        if ri is None:
            st = self.lib.gk_tfg_demod_process(self.inst, px, n, out)
        else:
            ri = np.ascontiguousarray(ri, dtype=dt)
            rq = None if rq is None else np.ascontiguousarray(rq, dtype=dt)
            if ri.shape != x.shape or (rq is not None and rq.shape != x.shape):
                raise ValueError("reference arrays must have the shape of the samples")
            pq = ffi.NULL if rq is None else ffi.cast("gk_real *", ffi.from_buffer(rq))
            st = self.lib.gk_tfg_demod_process_ext(self.inst, px,
                                                   ffi.cast("gk_real *", ffi.from_buffer(ri)),
                                                   pq, n, out)
        k = int(out.n_out)
        self.last_status = int(st)
        self.settled_from = int(out.settled_from)
        return (int(st), rate[:k].astype(np.float64), quad[:k].astype(np.float64),
                int(out.n_used), int(out.settled_from))

    def path(self) -> str:
        """"table" or "nco" (gk_tfg_demod_mode)."""
        p = self.ffi.new("gk_tfg_demod_path *")
        _check(self.lib.gk_tfg_demod_mode(self.inst, p), "gk_tfg_demod_mode", self.real)
        return "table" if p[0] == self.lib.GK_TFG_PATH_TABLE else "nco"

    def process_codes(self, codes, adc_scale: float = 1.0, adc_offset: float = 0.0,
                      code_min: int = -32768, code_max: int = 32767, count_clip: bool = True,
                      bits: int = 16) -> tuple[int, np.ndarray, np.ndarray, int, int]:
        """Integer ADC codes through gk_tfg_demod_process_i16 (bits=16) or _i32 (bits=32).
        Returns (status, rate, quad, n_used, n_clip)."""
        ffi = self.ffi
        ctype, dt = ("int16_t", np.int16) if bits == 16 else ("int32_t", np.int32)
        c = np.ascontiguousarray(codes, dtype=dt)
        cap = c.size // self.decim + 2
        dtr = binding.real_dtype(self.real)
        rate = np.empty(cap, dtype=dtr)
        quad = np.empty(cap, dtype=dtr)
        adc = ffi.new("gk_tfg_adc *")
        _check(self.lib.gk_tfg_adc_default(adc), "gk_tfg_adc_default", self.real)
        adc.scale, adc.offset = adc_scale, adc_offset
        adc.code_min, adc.code_max, adc.count_clip = code_min, code_max, int(bool(count_clip))
        out = ffi.new("gk_tfg_demod_out *")
        out.rate = ffi.cast("gk_real *", ffi.from_buffer(rate))
        out.quad = ffi.cast("gk_real *", ffi.from_buffer(quad))
        out.cap = cap
        fn = self.lib.gk_tfg_demod_process_i16 if bits == 16 else self.lib.gk_tfg_demod_process_i32
        st = int(fn(self.inst, ffi.cast(ctype + " *", ffi.from_buffer(c)), c.size, adc, out))
        k = int(out.n_out)
        self.last_status = st
        self.settled_from = int(out.settled_from)
        return (st, rate[:k].astype(np.float64), quad[:k].astype(np.float64), int(out.n_used),
                int(out.n_clip))

    def process_raw(self, x, ri=None, rq=None) -> tuple[int, np.ndarray, np.ndarray, int]:
        """Returns (status, rate, quad, n_used)."""
        st, r, q, used, _ = self.process_out(x, ri, rq)
        return st, r, q, used

    def process(self, x, ri=None, rq=None) -> tuple[np.ndarray, np.ndarray]:
        """(rate, quad); raises GkError on an error status (GK_W_NOT_SETTLED is not one: see
        ``last_status`` and ``settled_from``)."""
        st, r, q, _, _ = self.process_out(x, ri, rq)
        _check(st, "gk_tfg_demod_process", self.real)
        return r, q

    def sample(self, x: float) -> tuple[int, int, float, float]:
        """Returns (status, ready, rate, quad)."""
        r = self.ffi.new("gk_real *")
        q = self.ffi.new("gk_real *")
        ready = self.ffi.new("int *")
        st = self.lib.gk_tfg_demod_sample(self.inst, x, r, q, ready)
        return int(st), int(ready[0]), float(r[0]), float(q[0])

    def response(self, f_hz: float) -> float:
        m = self.ffi.new("gk_real *")
        _check(self.lib.gk_tfg_demod_response(self.inst, f_hz, m), "gk_tfg_demod_response", self.real)
        return float(m[0])


def c_demod(samples, fs: float, f0: float, phase_rad: float = 0.0, cutoff_hz: float = 100.0,
            order: int = 4, decim: int = 1, scale: float = 1.0, reference=None,
            real: str = "double", lib_path: str | Path | None = None):
    """The C demodulator with the call shape of :func:`gyrosim.tfg.model.reference_demod`
    (``reference``: None, shape (N,) for r_i only, or (N, 2) for r_i, r_q). ``lib_path``: use
    that build of the library instead of the default one."""
    d = CDemod(fs, f0, phase_rad, cutoff_hz, order, decim, scale, real, lib_path).ok()
    if reference is None:
        return d.process(samples)
    r = np.asarray(reference, dtype=np.float64)
    if r.ndim == 1:
        return d.process(samples, r, None)
    return d.process(samples, r[:, 0], r[:, 1])


class CCap:
    """A C ``gk_tfg_cap`` instance (validated once at init; ``init_status``)."""

    def __init__(self, eps_as: float, d1: float, d2: float, real: str = "double",
                 fast_range: float | None = None):
        self.real = real
        self.ffi, self.lib = binding.load(real)
        cfg = self.ffi.new("gk_tfg_cap_config *")
        _check(self.lib.gk_tfg_cap_config_default(cfg), "gk_tfg_cap_config_default", real)
        cfg.eps_as, cfg.d1_m, cfg.d2_m = eps_as, d1, d2
        if fast_range is not None:
            cfg.fast_range = fast_range
        self.inst = self.ffi.new("gk_tfg_cap *")
        self.init_status = int(self.lib.gk_tfg_cap_init(self.inst, cfg))

    def ok(self) -> "CCap":
        _check(self.init_status, "gk_tfg_cap_init", self.real)
        return self

    def _scalar(self, fn, name: str, *args) -> float:
        out = self.ffi.new("gk_real *")
        _check(fn(self.inst, *args, out), name, self.real)
        return float(out[0])

    def invert(self, dc: float) -> float:
        return self._scalar(self.lib.gk_tfg_cap_invert, "gk_tfg_cap_invert", dc)

    def forward(self, v: float) -> float:
        return self._scalar(self.lib.gk_tfg_cap_forward, "gk_tfg_cap_forward", v)

    def gain(self) -> float:
        return self._scalar(self.lib.gk_tfg_cap_gain, "gk_tfg_cap_gain")

    def linearize(self, dcl: float, dcr: float) -> float:
        return self._scalar(self.lib.gk_tfg_cap_linearize, "gk_tfg_cap_linearize", dcl, dcr)

    def fast_info(self) -> tuple[int, float]:
        """(terms, error bound in m) of the fast path of gk_tfg_cap_linearize."""
        n = self.ffi.new("uint32_t *")
        err = self.ffi.new("gk_real *")
        _check(self.lib.gk_tfg_cap_fast_info(self.inst, n, err), "gk_tfg_cap_fast_info", self.real)
        return int(n[0]), float(err[0])


def _vec(fn, *arrays):
    flat = [np.ravel(np.asarray(a, dtype=np.float64)) for a in arrays]
    return np.array([fn(*(float(v) for v in vals)) for vals in zip(*flat)]).reshape(np.shape(arrays[0]))


def c_cap_invert(dC, eps_as: float, d1: float, d2: float, real: str = "double") -> np.ndarray:
    """Vectorised gk_tfg_cap_invert: displacement (m) for readouts dC (F)."""
    return _vec(CCap(eps_as, d1, d2, real).ok().invert, dC)


def c_cap_forward(v, eps_as: float, d1: float, d2: float, real: str = "double") -> np.ndarray:
    """Vectorised gk_tfg_cap_forward: readout dC (F) for displacements v (m)."""
    return _vec(CCap(eps_as, d1, d2, real).ok().forward, v)


def c_cap_gain(eps_as: float, d1: float, d2: float, real: str = "double") -> float:
    return CCap(eps_as, d1, d2, real).ok().gain()


def c_cap_linearize(dcl, dcr, eps_as: float, d1: float, d2: float, real: str = "double") -> np.ndarray:
    """Vectorised gk_tfg_cap_linearize: G*(v_L - v_R) (F)."""
    return _vec(CCap(eps_as, d1, d2, real).ok().linearize, dcl, dcr)


def c_cap_status(eps_as: float, d1: float, d2: float, real: str = "double") -> int:
    """The status gk_tfg_cap_init returns for this configuration."""
    return CCap(eps_as, d1, d2, real).init_status
