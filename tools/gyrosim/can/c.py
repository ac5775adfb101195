"""The one binding of the C frame codec (include/gyrokit/frame.h), on cffi.

Layouts, prototypes, enum values and status codes come from the public headers through
:func:`gyrosim.binding.load`; nothing here restates them. ``FrameCodec(real)`` owns one C
transmitter (alive counters) and one C receiver (counter check)::

    codec = FrameCodec("double")
    st, frame = codec.pack("tfg_rate", 100.0, 0.5)      # frame: CanFrame(id, data, dlc)
    st, dec = codec.unpack(frame.id, frame.data)          # dec: dict(type, counter, flags, a, b)

Statuses are the library's gk_status integers (compare with ``status("GK_E_CRC")`` or
``lib.GK_E_CRC``). Frame type names are the ``gk_frame_type`` enumerators without their prefix,
lower case ("tfg_rate", ..., "status"); ``TYPES``, ``IDS``, ``TYPE_OF_ID``, ``MESSAGE`` (DBC
message names), ``E2E`` (the check status names, lower case: "ok", "nonewdata", ...) and
``FLAG_SAT_A`` .. ``FLAG_ERR`` are read from the double library's headers on first use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from .. import binding


def _lib(real: str = "double") -> tuple[Any, Any]:
    return binding.load(real)


def _enum_names(real: str, ctype: str, prefix: str) -> tuple[str, ...]:
    """Enumerator names of ``ctype`` in value order, prefix stripped, lower case."""
    ffi, _ = _lib(real)
    elems = ffi.typeof(ctype).elements  # value -> name
    return tuple(elems[v][len(prefix):].lower() for v in sorted(elems)
                 if elems[v].startswith(prefix) and not elems[v].endswith("_COUNT"))


@lru_cache(maxsize=None)
def types(real: str = "double") -> tuple[str, ...]:
    """Frame type names indexed by gk_frame_type ("tfg_rate", ..., "status")."""
    return _enum_names(real, "gk_frame_type", "GK_FRAME_")


@lru_cache(maxsize=None)
def ids(real: str = "double") -> dict[str, int]:
    """Frame type name -> 11-bit CAN ID (gk_frame_id)."""
    _, lib = _lib(real)
    return {t: int(lib.gk_frame_id(i)) for i, t in enumerate(types(real))}


def type_index(type_: str, real: str = "double") -> int:
    """gk_frame_type value of a type name (ValueError for an unknown name)."""
    try:
        return types(real).index(type_)
    except ValueError:
        raise ValueError(f"unknown frame type {type_!r}; one of {types(real)}") from None


def status(name: str, real: str = "double") -> int:
    """Value of a gk_status enumerator, e.g. status("GK_E_CRC")."""
    return binding.status_codes(real)[name]


def __getattr__(name: str):
    if name == "TYPES":
        return types()
    if name == "IDS":
        return ids()
    if name == "TYPE_OF_ID":
        return {v: k for k, v in ids().items()}
    if name == "MESSAGE":
        return {t: "GK_" + t.upper() for t in types()}
    if name == "E2E":
        return _enum_names("double", "gk_frame_e2e", "GK_E2E_")
    if name.startswith("FLAG_") or name.startswith("COND_") or name.startswith("SRC_"):
        _, lib = _lib("double")
        try:
            return int(getattr(lib, "GK_FRAME_" + name))
        except AttributeError:
            pass
    raise AttributeError(name)


@dataclass
class CanFrame:
    id: int
    data: bytes
    dlc: int = 8
    extended: bool = False


def crc8_h2f(data: bytes, real: str = "double") -> int:
    """gk_crc8_h2f of the bytes."""
    ffi, lib = _lib(real)
    raw = bytes(data)
    buf = ffi.new("uint8_t[]", raw) if raw else ffi.new("uint8_t[1]")
    return int(lib.gk_crc8_h2f(buf, len(raw)))


def default_data_id(type_: str, counter: int, real: str = "double") -> int:
    """gk_frame_default_data_id of a frame type name and counter."""
    _, lib = _lib(real)
    return int(lib.gk_frame_default_data_id(type_index(type_, real), int(counter)))


def data_id_list(type_: str, real: str = "double") -> bytes:
    """The default 16-entry E2E DataIDList of a frame type."""
    return bytes(default_data_id(type_, c, real) for c in range(16))


def frame_crc(data: bytes, data_id: int, real: str = "double") -> int:
    """The C frame CRC of an 8-byte payload (byte 0 not covered) with the given data ID."""
    ffi, lib = _lib(real)
    buf = ffi.new("uint8_t[8]", bytes(data)[:8].ljust(8, b"\0"))
    return int(lib.gk_frame_crc(buf, int(data_id)))


def signal_range(type_: str, sig: int, real: str = "double") -> tuple[float, float, float]:
    """(min, max, scale) of signal sig (0 = A, 1 = B) in physical units."""
    ffi, lib = _lib(real)
    mn, mx, sc = ffi.new("gk_real *"), ffi.new("gk_real *"), ffi.new("gk_real *")
    st = lib.gk_frame_signal_range(type_index(type_, real), sig, mn, mx, sc)
    if st != lib.GK_OK:
        raise binding.GkError(st, f"gk_frame_signal_range({type_}, {sig})", real)
    return float(mn[0]), float(mx[0]), float(sc[0])


def cond_of(st: int, real: str = "double") -> int:
    """Status-frame condition bits of a library status (gk_frame_cond_of)."""
    _, lib = _lib(real)
    return int(lib.gk_frame_cond_of(int(st)))


class FrameCodec:
    """One C transmitter (alive counters) and one C receiver (counter check).

    Init errors (a rejected max_delta, counter_start or period) raise :class:`binding.GkError`
    (status GK_E_CONFIG). ``periods_us`` maps frame type names to the expected period in us
    (deadline monitoring: call :meth:`tick` with each frame's arrival time)."""

    def __init__(self, real: str = "double", max_delta: int = 7, counter_start: int = 0,
                 periods_us: dict[str, int] | None = None, late_pct: int = 50):
        self.real = real
        self.ffi, self.lib = _lib(real)
        ffi, lib = self.ffi, self.lib
        self._types = types(real)
        self._status_id = int(lib.GK_FRAME_ID_STATUS)
        self._seq = _enum_names(real, "gk_frame_e2e", "GK_E2E_")
        self._ok_or_counter = (int(lib.GK_OK), int(lib.GK_E_COUNTER))
        tc = ffi.new("gk_frame_tx_config *")
        rc = ffi.new("gk_frame_rx_config *")
        binding.check(lib.gk_frame_tx_config_default(tc), "gk_frame_tx_config_default", real)
        binding.check(lib.gk_frame_rx_config_default(rc), "gk_frame_rx_config_default", real)
        if not (0 <= int(counter_start) <= 255 and 0 <= int(max_delta) <= 255):
            raise binding.GkError(lib.GK_E_CONFIG, "frame codec config", real)
        tc.counter_start = int(counter_start)
        rc.max_delta = int(max_delta)
        if not 0 <= int(late_pct) <= 255:
            raise binding.GkError(lib.GK_E_CONFIG, "frame codec config", real)
        rc.late_pct = int(late_pct)
        for name, p in (periods_us or {}).items():
            if not 0 <= int(p) <= 0xFFFFFFFF:
                raise binding.GkError(lib.GK_E_CONFIG, "frame codec period", real)
            rc.period_us[type_index(name, real)] = int(p)
        self._tx = ffi.new("gk_frame_tx *")
        self._rx = ffi.new("gk_frame_rx *")
        binding.check(lib.gk_frame_tx_init(self._tx, tc), "gk_frame_tx_init", real)
        binding.check(lib.gk_frame_rx_init(self._rx, rc), "gk_frame_rx_init", real)
        self._f = ffi.new("gk_can_frame *")
        self._d = ffi.new("gk_frame_data *")
        self._s = ffi.new("gk_frame_status *")
        self._late = ffi.new("uint32_t *")

    def reset_tx(self) -> None:
        binding.check(self.lib.gk_frame_tx_reset(self._tx), "gk_frame_tx_reset", self.real)

    def reset_rx(self) -> None:
        binding.check(self.lib.gk_frame_rx_reset(self._rx), "gk_frame_rx_reset", self.real)

    def _frame(self) -> CanFrame:
        f = self._f
        return CanFrame(int(f.id), bytes(self.ffi.buffer(f.data, 8)), int(f.dlc), bool(f.extended))

    def tick(self, now_us: int) -> tuple[int, list[str]]:
        """gk_frame_rx_tick: (status, names of the frame types whose deadline passed)."""
        st = int(self.lib.gk_frame_rx_tick(self._rx, int(now_us) & 0xFFFFFFFF, self._late))
        m = int(self._late[0])
        return st, [t for i, t in enumerate(self._types) if (m >> i) & 1]

    def pack_fm_freq(self, f1_hz: float, f2_hz: float, flags: int = 0
                     ) -> tuple[int, CanFrame | None]:
        """gk_frame_pack_fm_freq from the two mode frequencies in Hz: f1 rounded to integer
        mHz, the split f1 - f2 to integer 1e-5 Hz (Python floats: exact at 100 kHz)."""
        if not (0 <= int(flags) <= 255 and math.isfinite(f1_hz) and math.isfinite(f2_hz)):
            return int(self.lib.GK_E_RANGE if math.isfinite(f1_hz) and math.isfinite(f2_hz)
                       else self.lib.GK_E_INVALID), None
        f1 = min(max(round(f1_hz * 1000.0), 0), 0xFFFFFFFF)
        sp = min(max(round((f1_hz - f2_hz) * 1e5), -(1 << 31)), (1 << 31) - 1)
        st = int(self.lib.gk_frame_pack_fm_freq(self._tx, f1, sp, int(flags), self._f))
        return st, (self._frame() if st >= 0 else None)

    def pack_fm_freq_raw(self, f1_mhz: int, split_1e5hz: int, flags: int = 0
                         ) -> tuple[int, CanFrame | None]:
        """gk_frame_pack_fm_freq with the integers themselves."""
        if not (0 <= int(flags) <= 255 and 0 <= int(f1_mhz) <= 0xFFFFFFFF
                and -(1 << 31) <= int(split_1e5hz) < (1 << 31)):
            return int(self.lib.GK_E_RANGE), None
        st = int(self.lib.gk_frame_pack_fm_freq(self._tx, int(f1_mhz), int(split_1e5hz),
                                                int(flags), self._f))
        return st, (self._frame() if st >= 0 else None)

    def pack_fm_rate(self, rate_dps: float, split_hz: float, flags: int = 0,
                     lock: int = 0) -> tuple[int, CanFrame | None]:
        """gk_frame_pack_fm_rate: FM_RATE with the FM lock field (a gk_frame_fm_lock value:
        0 acquiring, 1 locked, 2 lost) in bits 61..63."""
        if not (0 <= int(flags) <= 255 and 0 <= int(lock) <= 255):
            return int(self.lib.GK_E_RANGE), None
        st = int(self.lib.gk_frame_pack_fm_rate(self._tx, rate_dps, split_hz, int(flags),
                                                int(lock), self._f))
        return st, (self._frame() if st >= 0 else None)

    def pack(self, type_: str, a: float, b: float, flags: int = 0) -> tuple[int, CanFrame | None]:
        """gk_frame_pack; flags an int 0..255 (WARN/ERR). (status, frame or None on error).
        For "fm_freq", a and b are the two mode frequencies f1, f2 in Hz (the frame carries
        f1 and the split f1 - f2, packed from integers by :meth:`pack_fm_freq`)."""
        if not 0 <= int(flags) <= 255:
            return int(self.lib.GK_E_RANGE), None
        if type_ == "fm_freq":
            return self.pack_fm_freq(a, b, flags)
        st = int(self.lib.gk_frame_pack(self._tx, type_index(type_, self.real), a, b,
                                        int(flags), self._f))
        return st, (self._frame() if st >= 0 else None)

    def pack_status(self, source: int, last_status: int, cond: int, err_count: int,
                    warn_count: int) -> tuple[int, CanFrame | None]:
        s = self._s
        s.counter = 0
        s.source = int(source)
        s.last_status = int(last_status)
        s.cond = int(cond)
        s.err_count = int(err_count)
        s.warn_count = int(warn_count)
        st = int(self.lib.gk_frame_pack_status(self._tx, s, self._f))
        return st, (self._frame() if st >= 0 else None)

    def unpack(self, can_id: int, data: bytes, extended: bool = False,
               check_counter: bool = True) -> tuple[int, dict | None]:
        """Decode a frame of any type; returns (gk_status, dict or None)."""
        f = self._f
        raw = bytes(data)
        f.id = int(can_id) & 0xFFFFFFFF
        f.extended = 1 if extended else 0
        f.dlc = min(len(raw), 255)
        self.ffi.memmove(f.data, raw[:8].ljust(8, b"\0"), 8)
        rx = self._rx if check_counter else self.ffi.NULL
        if can_id == self._status_id and not extended:
            s = self._s
            st = int(self.lib.gk_frame_unpack_status(rx, f, s))
            if st not in self._ok_or_counter:
                return st, None
            out = {"type": "status", "counter": int(s.counter), "source": int(s.source),
                   "last_status": int(s.last_status), "cond": int(s.cond),
                   "err_count": int(s.err_count), "warn_count": int(s.warn_count)}
        else:
            d = self._d
            st = int(self.lib.gk_frame_unpack(rx, f, d))
            if st not in self._ok_or_counter:
                return st, None
            out = {"type": self._types[int(d.type)], "counter": int(d.counter),
                   "flags": int(d.flags), "a": float(d.a), "b": float(d.b),
                   "raw_a": int(d.raw_a), "raw_b": int(d.raw_b), "ext": int(d.ext)}
            if out["type"] == "fm_freq":
                out["f1"] = out["raw_a"] / 1000.0
                out["split"] = out["raw_b"] / 1e5
                out["f2"] = out["f1"] - out["split"]
        if check_counter:
            out["e2e"] = self._seq[int(self._rx.e2e)]
            out["lost"] = int(self._rx.lost)
        return st, out


# ---------------------------------------------------------------------------------------------
# SAE J1939 profile (include/gyrokit/j1939.h): PGN 61482 Angular Rate Information
# ---------------------------------------------------------------------------------------------

J1939_FIELDS = ("pitch", "roll", "yaw")


class J1939Codec:
    """One C J1939 ARI transmitter. ``fields`` maps gyro input i to an ARI field name
    ("pitch", "roll", "yaw" or None); default: input 0 -> yaw. Init errors raise
    :class:`binding.GkError` (GK_E_CONFIG)."""

    def __init__(self, real: str = "double", priority: int = 3, source_address: int = 0x80,
                 latency: int = 0xFF, fields: tuple | list = ("yaw",)):
        self.real = real
        self.ffi, self.lib = _lib(real)
        ffi, lib = self.ffi, self.lib
        cfg = ffi.new("gk_j1939_tx_config *")
        binding.check(lib.gk_j1939_tx_config_default(cfg), "gk_j1939_tx_config_default", real)
        n_in = int(lib.GK_J1939_INPUTS)
        fl = list(fields) + [None] * (n_in - len(fields))
        if len(fl) > n_in or not all(0 <= int(v) <= 255 for v in (priority, source_address,
                                                                      latency)):
            raise binding.GkError(lib.GK_E_CONFIG, "j1939 codec config", real)
        for i, f in enumerate(fl):
            if f is not None and f not in J1939_FIELDS:
                raise ValueError(f"unknown J1939 field {f!r}; one of {J1939_FIELDS}")
            cfg.field[i] = (int(lib.GK_J1939_FIELD_NONE) if f is None
                            else int(getattr(lib, "GK_J1939_FIELD_" + f.upper())))
        cfg.priority = int(priority)
        cfg.source_address = int(source_address)
        cfg.latency = int(latency)
        self.n_inputs = n_in
        first = fl[0] if fl and fl[0] is not None else "yaw"
        self.field_signal = "ARI_" + first.capitalize() + "Rate"  # DBC signal of input 0
        self._tx = ffi.new("gk_j1939_tx *")
        binding.check(lib.gk_j1939_tx_init(self._tx, cfg), "gk_j1939_tx_init", real)
        self._in = ffi.new("gk_j1939_input *")
        self._f = ffi.new("gk_can_frame *")
        self._d = ffi.new("gk_j1939_ari *")
        idp = ffi.new("uint32_t *")
        binding.check(lib.gk_j1939_tx_id(self._tx, idp), "gk_j1939_tx_id", real)
        self.can_id = int(idp[0])

    def pack(self, rates_dps, foms=()) -> tuple[int, CanFrame | None]:
        """gk_j1939_pack_ari: rates per gyro input (deg/s), figures of merit (0..3, default 0)."""
        rates = list(rates_dps) + [0.0] * (self.n_inputs - len(rates_dps))
        fo = list(foms) + [0] * (self.n_inputs - len(foms))
        for i in range(self.n_inputs):
            self._in.rate_dps[i] = float(rates[i])
            if not 0 <= int(fo[i]) <= 255:
                return int(self.lib.GK_E_RANGE), None
            self._in.fom[i] = int(fo[i])
        st = int(self.lib.gk_j1939_pack_ari(self._tx, self._in, self._f))
        if st < 0:
            return st, None
        f = self._f
        return st, CanFrame(int(f.id), bytes(self.ffi.buffer(f.data, 8)), int(f.dlc),
                            bool(f.extended))

    def unpack(self, can_id: int, data: bytes, extended: bool = True) -> tuple[int, dict | None]:
        """gk_j1939_unpack_ari: (status, dict(priority, source_address, pitch/roll/yaw
        (deg/s or None when not available), raw, fom, latency))."""
        f = self._f
        raw = bytes(data)
        f.id = int(can_id) & 0xFFFFFFFF
        f.extended = 1 if extended else 0
        f.dlc = min(len(raw), 255)
        self.ffi.memmove(f.data, raw[:8].ljust(8, b"\0"), 8)
        st = int(self.lib.gk_j1939_unpack_ari(f, self._d))
        if st != int(self.lib.GK_OK):
            return st, None
        d = self._d
        out = {"priority": int(d.priority), "source_address": int(d.source_address),
               "latency": int(d.latency), "raw": [int(d.raw[i]) for i in range(3)],
               "fom": [int(d.fom[i]) for i in range(3)]}
        for i, name in enumerate(J1939_FIELDS):
            out[name] = float(d.rate_dps[i]) if d.valid[i] else None
        return st, out
