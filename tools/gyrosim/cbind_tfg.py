"""ctypes wrappers of the C TFG demodulator and capacitance linearisation (include/gyrokit/tfg.h).

Test/benchmark plumbing only: the reference model is :mod:`gyrosim.tfg`, which never calls this.

* :class:`CDemod` - one C demodulator instance (``gk_tfg_demod``), block/sample/external mode.
* :func:`c_demod` - same call shape as :func:`gyrosim.tfg.reference_demod`.
* :func:`c_cap_invert`, :func:`c_cap_forward`, :func:`c_cap_gain`, :func:`c_cap_linearize`.
"""

from __future__ import annotations

import ctypes

import numpy as np

from gyrosim import binding
from gyrosim.binding import (  # noqa: F401  (re-exported status codes)
    GK_OK, GK_E_NULL, GK_E_INVALID, GK_E_RANGE, GK_E_CONFIG, GK_E_NOT_INIT, GK_E_OVERFLOW, GK_E_BUFFER,
)


# Upper bound of sizeof(gk_tfg_demod) (the exact size is 248 B in double, 344 B with
# -DGK_TFG_MAX_ORDER=8); the storage
# is a uint64 array, so it is 8-byte aligned like the C struct.
_INSTANCE_BYTES = 2048


class GkError(RuntimeError):
    """A C call returned an error status."""

    def __init__(self, status: int, what: str, real: str = "double"):
        self.status = int(status)
        super().__init__(f"{what}: {binding.status_str(status, real)} ({status})")


def _config_type(real: str):
    R = binding.real_ctype(real)

    class Config(ctypes.Structure):
        _fields_ = [("fs_hz", R), ("f0_hz", R), ("phase_rad", R), ("cutoff_hz", R),
                    ("order", ctypes.c_int), ("decim", ctypes.c_uint32), ("scale", R)]

    return Config


_CONFIG = {}


_OTHER_LIBS = {}


def _lib(real: str, lib_path=None):
    """The library of ``real`` (default build), or the one at ``lib_path`` (e.g. a build with
    another -DGK_TFG_MAX_ORDER)."""
    if lib_path is None:
        lib = binding.load_ctypes(real)
    else:
        key = (real, str(lib_path))
        if key not in _OTHER_LIBS:
            _OTHER_LIBS[key] = ctypes.CDLL(str(lib_path))
        lib = _OTHER_LIBS[key]
    if getattr(lib, "_tfg_ready", False):
        return lib
    R = binding.real_ctype(real)
    PR = ctypes.POINTER(R)
    if real not in _CONFIG:  # one ctypes type per real type, shared by every loaded build
        _CONFIG[real] = _config_type(real)
    Cfg = _CONFIG[real]
    vp = ctypes.c_void_p
    sz = ctypes.c_size_t
    psz = ctypes.POINTER(ctypes.c_size_t)
    lib.gk_tfg_demod_config_default.argtypes = [ctypes.POINTER(Cfg)]
    lib.gk_tfg_demod_init.argtypes = [vp, ctypes.POINTER(Cfg)]
    lib.gk_tfg_demod_reset.argtypes = [vp]
    lib.gk_tfg_demod_process.argtypes = [vp, PR, sz, PR, PR, sz, psz, psz]
    lib.gk_tfg_demod_process_ext.argtypes = [vp, PR, PR, PR, sz, PR, PR, sz, psz, psz]
    lib.gk_tfg_demod_sample.argtypes = [vp, R, PR, PR, ctypes.POINTER(ctypes.c_int)]
    lib.gk_tfg_demod_response.argtypes = [vp, R, PR]
    lib.gk_tfg_demod_output_rate.argtypes = [vp, PR]
    for f in ("gk_tfg_demod_config_default", "gk_tfg_demod_init", "gk_tfg_demod_reset",
              "gk_tfg_demod_process", "gk_tfg_demod_process_ext", "gk_tfg_demod_sample",
              "gk_tfg_demod_response", "gk_tfg_demod_output_rate", "gk_tfg_cap_check",
              "gk_tfg_cap_forward", "gk_tfg_cap_invert", "gk_tfg_cap_gain",
              "gk_tfg_cap_linearize"):
        getattr(lib, f).restype = ctypes.c_int

    if real + "_cap" not in _CONFIG:
        class Cap(ctypes.Structure):
            _fields_ = [("eps_as", R), ("d1_m", R), ("d2_m", R)]

        _CONFIG[real + "_cap"] = Cap
    Cap = _CONFIG[real + "_cap"]
    lib.gk_tfg_cap_check.argtypes = [ctypes.POINTER(Cap)]
    lib.gk_tfg_cap_forward.argtypes = [ctypes.POINTER(Cap), R, PR]
    lib.gk_tfg_cap_invert.argtypes = [ctypes.POINTER(Cap), R, PR]
    lib.gk_tfg_cap_gain.argtypes = [ctypes.POINTER(Cap), PR]
    lib.gk_tfg_cap_linearize.argtypes = [ctypes.POINTER(Cap), R, R, PR]
    lib._tfg_ready = True
    return lib


def _np_real(real: str):
    return np.float64 if real == "double" else np.float32


def _ptr(a, real):
    if a is None:
        return None
    return a.ctypes.data_as(ctypes.POINTER(binding.real_ctype(real)))


class CDemod:
    """A C ``gk_tfg_demod`` instance. ``init_status`` holds the init result; methods raise
    :class:`GkError` on any other error unless documented otherwise."""

    def __init__(self, fs, f0, phase_rad=0.0, cutoff_hz=100.0, order=4, decim=1, scale=1.0,
                 real="double", lib_path=None):
        self.real = real
        self.lib = _lib(real, lib_path)
        cfg = _CONFIG[real]()
        self.lib.gk_tfg_demod_config_default(ctypes.byref(cfg))
        cfg.fs_hz, cfg.f0_hz, cfg.phase_rad = fs, f0, phase_rad
        cfg.cutoff_hz, cfg.order, cfg.decim, cfg.scale = cutoff_hz, int(order), int(decim), scale
        self.cfg = cfg
        self.decim = int(decim)
        self._mem = (ctypes.c_uint64 * (_INSTANCE_BYTES // 8))()
        self.init_status = self.lib.gk_tfg_demod_init(self._mem, ctypes.byref(cfg))

    def _check(self, st, what):
        if st != GK_OK:
            raise GkError(st, what, self.real)

    def ok(self):
        self._check(self.init_status, "gk_tfg_demod_init")
        return self

    def reset(self):
        self._check(self.lib.gk_tfg_demod_reset(self._mem), "gk_tfg_demod_reset")

    def process_raw(self, x, ri=None, rq=None):
        """Returns (status, rate, quad, n_used); rate/quad hold the outputs produced."""
        dt = _np_real(self.real)
        x = np.ascontiguousarray(x, dtype=dt)
        n = x.size
        cap = n // self.decim + 2
        rate = np.empty(cap, dtype=dt)
        quad = np.empty(cap, dtype=dt)
        no = ctypes.c_size_t(0)
        used = ctypes.c_size_t(0)
        if ri is None:
            st = self.lib.gk_tfg_demod_process(self._mem, _ptr(x, self.real), n,
                                               _ptr(rate, self.real), _ptr(quad, self.real), cap,
                                               ctypes.byref(no), ctypes.byref(used))
        else:
            ri = np.ascontiguousarray(ri, dtype=dt)
            rq = None if rq is None else np.ascontiguousarray(rq, dtype=dt)
            if ri.shape != x.shape or (rq is not None and rq.shape != x.shape):
                raise ValueError("reference arrays must have the shape of the samples")
            st = self.lib.gk_tfg_demod_process_ext(self._mem, _ptr(x, self.real),
                                                   _ptr(ri, self.real), _ptr(rq, self.real), n,
                                                   _ptr(rate, self.real), _ptr(quad, self.real),
                                                   cap, ctypes.byref(no), ctypes.byref(used))
        k = no.value
        return st, rate[:k].astype(np.float64), quad[:k].astype(np.float64), used.value

    def process(self, x, ri=None, rq=None):
        st, r, q, _ = self.process_raw(x, ri, rq)
        self._check(st, "gk_tfg_demod_process")
        return r, q

    def sample(self, x):
        """Returns (status, ready, rate, quad)."""
        R = binding.real_ctype(self.real)
        r, q, ready = R(0), R(0), ctypes.c_int(0)
        st = self.lib.gk_tfg_demod_sample(self._mem, x, ctypes.byref(r), ctypes.byref(q),
                                          ctypes.byref(ready))
        return st, ready.value, float(r.value), float(q.value)

    def response(self, f_hz):
        R = binding.real_ctype(self.real)
        m = R(0)
        self._check(self.lib.gk_tfg_demod_response(self._mem, f_hz, ctypes.byref(m)),
                    "gk_tfg_demod_response")
        return float(m.value)


def c_demod(samples, fs, f0, phase_rad=0.0, cutoff_hz=100.0, order=4, decim=1, scale=1.0,
            reference=None, real="double", lib_path=None):
    """The C demodulator with the call shape of :func:`gyrosim.tfg.reference_demod`
    (``reference``: None, shape (N,) for r_i only, or (N, 2) for r_i, r_q). ``lib_path``: use
    that build of the library instead of the default one."""
    d = CDemod(fs, f0, phase_rad, cutoff_hz, order, decim, scale, real, lib_path).ok()
    if reference is None:
        return d.process(samples)
    r = np.asarray(reference, dtype=np.float64)
    if r.ndim == 1:
        return d.process(samples, r, None)
    return d.process(samples, r[:, 0], r[:, 1])


def _cap(real, eps_as, d1, d2):
    lib = _lib(real)
    c = _CONFIG[real + "_cap"](eps_as, d1, d2)
    return lib, c


def _scalar_call(real, fn, cfg, *args):
    R = binding.real_ctype(real)
    out = R(0)
    st = fn(ctypes.byref(cfg), *args, ctypes.byref(out))
    if st != GK_OK:
        raise GkError(st, fn.__name__, real)
    return float(out.value)


def c_cap_invert(dC, eps_as, d1, d2, real="double"):
    """Vectorised gk_tfg_cap_invert: displacement (m) for readouts dC (F)."""
    lib, c = _cap(real, eps_as, d1, d2)
    return np.array([_scalar_call(real, lib.gk_tfg_cap_invert, c, float(v))
                     for v in np.ravel(np.asarray(dC, dtype=np.float64))]).reshape(np.shape(dC))


def c_cap_forward(v, eps_as, d1, d2, real="double"):
    lib, c = _cap(real, eps_as, d1, d2)
    return np.array([_scalar_call(real, lib.gk_tfg_cap_forward, c, float(x))
                     for x in np.ravel(np.asarray(v, dtype=np.float64))]).reshape(np.shape(v))


def c_cap_gain(eps_as, d1, d2, real="double"):
    lib, c = _cap(real, eps_as, d1, d2)
    return _scalar_call(real, lib.gk_tfg_cap_gain, c)


def c_cap_linearize(dcl, dcr, eps_as, d1, d2, real="double"):
    """Vectorised gk_tfg_cap_linearize: G*(v_L - v_R) (F)."""
    lib, c = _cap(real, eps_as, d1, d2)
    a = np.ravel(np.asarray(dcl, dtype=np.float64))
    b = np.ravel(np.asarray(dcr, dtype=np.float64))
    return np.array([_scalar_call(real, lib.gk_tfg_cap_linearize, c, float(x), float(y))
                     for x, y in zip(a, b)]).reshape(np.shape(dcl))


def c_cap_status(eps_as, d1, d2, real="double"):
    lib, c = _cap(real, eps_as, d1, d2)
    return lib.gk_tfg_cap_check(ctypes.byref(c))
