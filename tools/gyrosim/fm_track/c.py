"""The one binding of the C mode-frequency tracker (include/gyrokit/fm_track.h), cffi.

Layouts, constants and statuses come from the headers (``gyrosim.binding``); nothing here is
written by hand. :class:`CTracker` wraps one ``gk_fm_track`` instance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence

import numpy as np

from gyrosim import binding


@dataclass
class TrackOutput:
    """Outputs of one process run, one row per output (every D input samples)."""

    f_hz: np.ndarray      # (n_out, modes) tracked frequencies (Hz)
    df_hz: np.ndarray     # (n_out, modes) frequency minus the guess (Hz), full precision
    amp: np.ndarray       # (n_out, modes) amplitudes (peak, input units)
    lock: np.ndarray      # (n_out, modes) gk_fm_track_lock values
    locked: np.ndarray    # (n_out,) 1 when every mode is locked
    status: int           # status of the (last) call
    n_used: int           # input samples consumed


def config(real: str = "double", **fields: Any):
    """A ``gk_fm_track_config *`` filled with the defaults and the given fields
    (``f_hz`` may be a sequence)."""
    ffi, lib = binding.load(real)
    cfg = ffi.new("gk_fm_track_config *")
    binding.check(lib.gk_fm_track_config_default(cfg), "gk_fm_track_config_default", real)
    for k, v in fields.items():
        if k == "f_hz":
            for i, f in enumerate(v):
                cfg.f_hz[i] = float(f)
        else:
            setattr(cfg, k, v)
    return cfg


class CTracker:
    """One C tracker instance of the given real type."""

    def __init__(self, real: str = "double", **fields: Any):
        self.real = real
        self.ffi, self.lib = binding.load(real)
        self.inst = self.ffi.new("gk_fm_track *")
        self.cfg = config(real, **fields)
        st = self.lib.gk_fm_track_init(self.inst, self.cfg)
        binding.check(st, "gk_fm_track_init", real)
        self.modes = int(self.cfg.modes)
        self.decim = int(self.cfg.decim)

    def reset(self) -> None:
        binding.check(self.lib.gk_fm_track_reset(self.inst), "gk_fm_track_reset", self.real)

    def design(self) -> dict:
        """The loop figures of gk_fm_track_design() as a dict."""
        info = self.ffi.new("gk_fm_track_info *")
        binding.check(self.lib.gk_fm_track_design(self.inst, info), "gk_fm_track_design",
                      self.real)
        return {name: float(getattr(info, name)) for name, _ in
                self.ffi.typeof("gk_fm_track_info").fields}

    def get(self, mode: int) -> tuple[float, float, int]:
        f = self.ffi.new("gk_real *")
        a = self.ffi.new("gk_real *")
        lk = self.ffi.new("gk_fm_track_lock *")
        binding.check(self.lib.gk_fm_track_get(self.inst, mode, f, a, lk), "gk_fm_track_get",
                      self.real)
        return float(f[0]), float(a[0]), int(lk[0])

    def phase(self, mode: int) -> tuple[float, float]:
        t = self.ffi.new("gk_real *")
        f = self.ffi.new("gk_real *")
        binding.check(self.lib.gk_fm_track_phase(self.inst, mode, t, f), "gk_fm_track_phase",
                      self.real)
        return float(t[0]), float(f[0])

    def process(self, x: Sequence[float], y: Optional[Sequence[float]] = None,
                chunk: int = 1 << 16, raise_errors: bool = True) -> TrackOutput:
        """Runs the samples through gk_fm_track_process() in calls of ``chunk`` samples."""
        xa, xp = binding.as_real_array(self.ffi, self.real, x)
        n = len(xa)
        if y is None:
            ya, yp = None, self.ffi.NULL
        else:
            ya, yp = binding.as_real_array(self.ffi, self.real, y)
            if len(ya) != n:
                raise ValueError("x and y differ in length")
        cap_total = n // self.decim + 2
        out = self.ffi.new("gk_fm_track_out[]", cap_total)
        buf = self.ffi.new("gk_fm_track_buf *")
        nout = 0
        i = 0
        status = int(self.lib.GK_OK)
        while i < n:
            m = min(chunk, n - i)
            buf.out = out + nout
            buf.cap = cap_total - nout
            st = self.lib.gk_fm_track_process(self.inst, xp + i,
                                              yp + i if ya is not None else self.ffi.NULL,
                                              m, buf)
            nout += int(buf.n_out)
            i += int(buf.n_used)
            status = int(st)
            if st < 0:
                if raise_errors:
                    binding.check(st, "gk_fm_track_process", self.real)
                break
        return self._collect(out, nout, status, i)

    def _collect(self, out, nout: int, status: int, used: int) -> TrackOutput:
        M = self.modes
        buf = self.ffi.buffer(out, nout * self.ffi.sizeof("gk_fm_track_out"))
        dt = np.dtype({
            "names": ["f_hz", "df_hz", "amp", "lock", "locked"],
            "formats": [(binding.real_dtype(self.real), 2), (binding.real_dtype(self.real), 2),
                        (binding.real_dtype(self.real), 2), (np.int32, 2), np.int32],
            "offsets": [self.ffi.offsetof("gk_fm_track_out", "f_hz"),
                        self.ffi.offsetof("gk_fm_track_out", "df_hz"),
                        self.ffi.offsetof("gk_fm_track_out", "amp"),
                        self.ffi.offsetof("gk_fm_track_out", "lock"),
                        self.ffi.offsetof("gk_fm_track_out", "locked")],
            "itemsize": self.ffi.sizeof("gk_fm_track_out")})
        if self.ffi.sizeof("gk_fm_track_lock") != 4 or self.ffi.sizeof("int") != 4:
            raise RuntimeError("unexpected enum/int size")
        rec = np.frombuffer(buf, dtype=dt, count=nout)
        return TrackOutput(f_hz=rec["f_hz"][:, :M].astype(float),
                           df_hz=rec["df_hz"][:, :M].astype(float), amp=rec["amp"][:, :M].astype(float),
                           lock=rec["lock"][:, :M].copy(), locked=rec["locked"].copy(),
                           status=status, n_used=used)

    def sample(self, x: float, y: float = 0.0):
        """One sample pair: (status, ready, out-dict or None)."""
        o = self.ffi.new("gk_fm_track_out *")
        r = self.ffi.new("int *")
        st = int(self.lib.gk_fm_track_sample(self.inst, x, y, o, r))
        if not r[0]:
            return st, 0, None
        return st, 1, {"f_hz": [float(o.f_hz[i]) for i in range(self.modes)],
                       "amp": [float(o.amp[i]) for i in range(self.modes)],
                       "locked": int(o.locked)}
