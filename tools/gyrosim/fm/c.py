"""The binding of the C FM estimator (include/gyrokit/fm.h), through :mod:`gyrosim.binding`.

    est = Fm({"omega1": ..., "omega2": ..., "c1": ..., ...}, real="double")
    st, wn1, wn2 = est.forward(rate)
    st, rate, sens = est.rate_from_freqs(wa, wb)

Layouts, prototypes and status codes come from the public headers (cffi): the instance is
``ffi.new("gk_fm *")``, the configuration ``ffi.new("gk_fm_config *")``. Every call returns
the gk_status first; outputs the C function did not write stay NaN. ``Fm(..., check=True)``
raises :class:`gyrosim.binding.GkError` when init fails (else ``init_status`` says why).
Used by the C-vs-reference tests, the plots and the CAN bridge.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from gyrosim import binding

CFG_FIELDS = ("omega1", "omega2", "c1", "c2", "c3", "c4", "c21", "c31", "c22", "c32",
              "dead_zone_ratio", "freq_tol")

NAN = float("nan")


def config(cfg: Mapping[str, Any], real: str = "double"):
    """A ``gk_fm_config *`` from gk_fm_config_default() with the known keys of @p cfg set
    (other keys, e.g. the beam model's ``meta``, are ignored)."""
    ffi, lib = binding.load(real)
    c = ffi.new("gk_fm_config *")
    binding.check(lib.gk_fm_config_default(c), "gk_fm_config_default", real)
    for k, v in cfg.items():
        if k in CFG_FIELDS:
            setattr(c, k, float(v))
    return c


class Fm:
    """One C estimator instance (``gk_fm``), initialised from a dict of config fields."""

    def __init__(self, cfg: Mapping[str, Any], real: str = "double", check: bool = False):
        self.real = real
        self.ffi, self.lib = binding.load(real)
        self.cfg = config(cfg, real)
        self.inst = self.ffi.new("gk_fm *")
        self.init_status = int(self.lib.gk_fm_init(self.inst, self.cfg))
        if check:
            binding.check(self.init_status, "gk_fm_init", real)

    def _two(self, fn, *args: float) -> tuple[int, float, float]:
        a = self.ffi.new("gk_real *", NAN)
        b = self.ffi.new("gk_real *", NAN)
        st = fn(self.inst, *[float(x) for x in args], a, b)
        return int(st), float(a[0]), float(b[0])

    def reset(self) -> int:
        return int(self.lib.gk_fm_reset(self.inst))

    def forward(self, rate: float) -> tuple[int, float, float]:
        return self._two(self.lib.gk_fm_forward, rate)

    def amp(self, amp_lo: float, amp_hi: float | None = None):
        """A ``gk_fm_amp *`` (vector amplitudes of the lower/upper mode; one value: both)."""
        a = self.ffi.new("gk_fm_amp *")
        a.lo = float(amp_lo)
        a.hi = float(amp_lo if amp_hi is None else amp_hi)
        return a

    def forward_nl(self, rate: float, amp_lo: float,
                   amp_hi: float | None = None) -> tuple[int, float, float]:
        a = self.ffi.new("gk_real *", NAN)
        b = self.ffi.new("gk_real *", NAN)
        st = self.lib.gk_fm_forward_nl(self.inst, float(rate), self.amp(amp_lo, amp_hi), a, b)
        return int(st), float(a[0]), float(b[0])

    def split(self, rate: float) -> tuple[int, float, float]:
        return self._two(self.lib.gk_fm_split, rate)

    def rate_from_freqs(self, wa: float, wb: float) -> tuple[int, float, float]:
        return self._two(self.lib.gk_fm_rate_from_freqs, wa, wb)

    def rate_from_freqs_nl(self, wa: float, wb: float, amp_lo: float,
                           amp_hi: float | None = None) -> tuple[int, float, float]:
        """|rate| after removing the amplitude-dependent shift; amp_lo belongs to the lower
        of wa, wb (one amplitude: the same for both modes)."""
        a = self.ffi.new("gk_real *", NAN)
        b = self.ffi.new("gk_real *", NAN)
        st = self.lib.gk_fm_rate_from_freqs_nl(self.inst, float(wa), float(wb),
                                               self.amp(amp_lo, amp_hi), a, b)
        return int(st), float(a[0]), float(b[0])

    def rate_from_split(self, s: float) -> tuple[int, float, float]:
        return self._two(self.lib.gk_fm_rate_from_split, s)

    def critical_rate(self) -> tuple[int, float]:
        a = self.ffi.new("gk_real *", 0.0)
        st = self.lib.gk_fm_critical_rate(self.inst, a)
        return int(st), float(a[0])


def status(name: str, real: str = "double") -> int:
    """The value of a gk_status name (e.g. ``status("GK_E_NO_SOLUTION")``), from the header."""
    return binding.status_codes(real)[name]


def is_finite_estimate(st: int, value: float) -> bool:
    """An estimate the caller may use: OK or warning status and a finite value."""
    return st >= 0 and math.isfinite(value)
