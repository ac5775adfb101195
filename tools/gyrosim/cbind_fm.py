"""ctypes wrappers of the C FM estimator (include/gyrokit/fm.h).

    est = CFm({"omega1": ..., "omega2": ..., "c1": ..., ...}, real="double")
    st, wn1, wn2 = est.forward(rate)
    st, rate, sens = est.rate_from_freqs(wa, wb)

Every call returns the gk_status first; outputs the C function did not write stay NaN.
"""

from __future__ import annotations

import ctypes

from gyrosim import binding
from gyrosim.binding import (  # noqa: F401  (re-exported status codes)
    GK_OK, GK_W_DEAD_ZONE, GK_E_NULL, GK_E_INVALID, GK_E_RANGE, GK_E_CONFIG, GK_E_NOT_INIT, GK_E_OVERFLOW, GK_E_NO_SOLUTION, GK_E_CRITICAL,
)

CFG_FIELDS = ("omega1", "omega2", "c1", "c2", "c3", "c4", "c21", "c31", "c22", "c32",
              "dead_zone_ratio", "freq_tol")

# gk_fm is opaque here: a generously sized, malloc-aligned buffer holds it.
_FM_BUF = 1024


_CFG_TYPES: dict = {}
_SETUP: set = set()


def config_type(real: str = "double"):
    if real not in _CFG_TYPES:
        R = binding.real_ctype(real)
        _CFG_TYPES[real] = type(f"gk_fm_config_{real}", (ctypes.Structure,),
                                {"_fields_": [(f, R) for f in CFG_FIELDS]})
    return _CFG_TYPES[real]


def lib(real: str = "double"):
    L = binding.load_ctypes(real)
    if real not in _SETUP:
        R = binding.real_ctype(real)
        P = ctypes.POINTER(R)
        C = ctypes.POINTER(config_type(real))
        vp = ctypes.c_void_p
        sig = {
            "gk_fm_config_default": [C],
            "gk_fm_init": [vp, C],
            "gk_fm_forward": [vp, R, P, P],
            "gk_fm_split": [vp, R, P, P],
            "gk_fm_forward_nl": [vp, R, R, P, P],
            "gk_fm_rate_from_freqs": [vp, R, R, P, P],
            "gk_fm_rate_from_split": [vp, R, P, P],
            "gk_fm_rate_from_freqs_nl": [vp, R, R, R, P, P],
            "gk_fm_critical_rate": [vp, P],
        }
        for name, args in sig.items():
            fn = getattr(L, name)
            fn.argtypes = args
            fn.restype = ctypes.c_int
        _SETUP.add(real)
    return L


class CFm:
    """One initialised C estimator instance."""

    def __init__(self, cfg: dict, real: str = "double"):
        self.real = real
        self.L = lib(real)
        self.R = binding.real_ctype(real)
        self.cfg = config_type(real)()
        st = self.L.gk_fm_config_default(ctypes.byref(self.cfg))
        assert st == GK_OK
        for k, v in cfg.items():
            if k in CFG_FIELDS:
                setattr(self.cfg, k, float(v))
        self.buf = ctypes.create_string_buffer(_FM_BUF)
        self.init_status = self.L.gk_fm_init(self.buf, ctypes.byref(self.cfg))

    def _two(self, fn, *args):
        a, b = self.R(float("nan")), self.R(float("nan"))
        st = fn(self.buf, *[self.R(x) for x in args], ctypes.byref(a), ctypes.byref(b))
        return st, a.value, b.value

    def forward(self, rate):
        return self._two(self.L.gk_fm_forward, rate)

    def forward_nl(self, rate, gamma):
        return self._two(self.L.gk_fm_forward_nl, rate, gamma)

    def split(self, rate):
        return self._two(self.L.gk_fm_split, rate)

    def rate_from_freqs(self, wa, wb):
        return self._two(self.L.gk_fm_rate_from_freqs, wa, wb)

    def rate_from_freqs_nl(self, wa, wb, gamma):
        return self._two(self.L.gk_fm_rate_from_freqs_nl, wa, wb, gamma)

    def rate_from_split(self, s):
        return self._two(self.L.gk_fm_rate_from_split, s)

    def critical_rate(self):
        a = self.R(0.0)
        st = self.L.gk_fm_critical_rate(self.buf, ctypes.byref(a))
        return st, a.value
