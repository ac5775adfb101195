"""ctypes binding of the C frame codec (include/gyrokit/frame.h).

``FrameCodec(real)`` owns one transmitter and one receiver state of the C library::

    codec = FrameCodec("double")
    st, frame = codec.pack("tfg_rate", 100.0, 0.5)      # frame: CanFrame(id, data, dlc)
    st, dec = codec.unpack(frame.id, frame.data)          # dec: dict(type, counter, flags, a, b)

Status codes are the library's gk_status integers (see ``STATUS``).
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

from . import binding

TYPES = ("tfg_rate", "fm_freq", "fm_rate", "cvg_wave", "cvg_amp", "status")
IDS = {"tfg_rate": 0x110, "fm_freq": 0x120, "fm_rate": 0x121, "cvg_wave": 0x130,
       "cvg_amp": 0x131, "status": 0x1F0}
TYPE_OF_ID = {v: k for k, v in IDS.items()}
# DBC message names of the types
MESSAGE = {"tfg_rate": "GK_TFG_RATE", "fm_freq": "GK_FM_FREQ", "fm_rate": "GK_FM_RATE",
           "cvg_wave": "GK_CVG_WAVE", "cvg_amp": "GK_CVG_AMP", "status": "GK_STATUS"}

STATUS = {"OK": 0, "W_DEAD_ZONE": 1, "W_SATURATED": 2, "W_NOT_SETTLED": 3, "W_INACCURATE": 4,
          "E_NULL": -1, "E_INVALID": -2, "E_RANGE": -3, "E_CONFIG": -4, "E_NOT_INIT": -5,
          "E_NUMERIC": -6, "E_OVERFLOW": -7, "E_NO_SOLUTION": -8, "E_CRITICAL": -9,
          "E_DLC": -10, "E_CRC": -11, "E_COUNTER": -12, "E_ID": -13, "E_BUFFER": -14,
          "E_FAILED": -15}

FLAG_SAT_A, FLAG_SAT_B, FLAG_WARN, FLAG_ERR = 1, 2, 4, 8
SEQ = ("first", "ok", "lost", "repeated", "reordered")


class _CanFrame(ctypes.Structure):
    _fields_ = [("id", ctypes.c_uint32), ("extended", ctypes.c_uint8), ("dlc", ctypes.c_uint8),
                ("data", ctypes.c_uint8 * 8)]


class _Status(ctypes.Structure):
    _fields_ = [("counter", ctypes.c_uint8), ("source", ctypes.c_uint8),
                ("last_status", ctypes.c_int8), ("cond", ctypes.c_uint8),
                ("err_count", ctypes.c_uint16), ("warn_count", ctypes.c_uint16)]


class _Tx(ctypes.Structure):
    _fields_ = [("magic", ctypes.c_uint32), ("counter", ctypes.c_uint8 * 6)]


class _Rx(ctypes.Structure):
    _fields_ = [("magic", ctypes.c_uint32), ("max_delta", ctypes.c_uint8),
                ("seen", ctypes.c_uint8 * 6), ("last", ctypes.c_uint8 * 6),
                ("seq", ctypes.c_int), ("lost", ctypes.c_uint8)]


def _data_struct(real: str):
    rt = binding.real_ctype(real)

    class _Data(ctypes.Structure):
        _fields_ = [("type", ctypes.c_int), ("counter", ctypes.c_uint8),
                    ("flags", ctypes.c_uint8), ("a", rt), ("b", rt)]
    return _Data


_PROTO: dict[str, tuple] = {}


def lib(real: str = "double"):
    """The C library with the frame prototypes set."""
    L = binding.load_ctypes(real)
    if real not in _PROTO:
        rt = binding.real_ctype(real)
        D = _data_struct(real)
        P = ctypes.POINTER
        L.gk_crc8_j1850.restype = ctypes.c_uint8
        L.gk_crc8_j1850.argtypes = [ctypes.c_char_p, ctypes.c_uint32]
        L.gk_frame_crc.restype = ctypes.c_uint8
        L.gk_frame_crc.argtypes = [ctypes.c_uint32, P(ctypes.c_uint8)]
        L.gk_frame_tx_init.argtypes = [P(_Tx)]
        L.gk_frame_rx_init.argtypes = [P(_Rx), ctypes.c_uint8]
        L.gk_frame_rx_reset.argtypes = [P(_Rx)]
        L.gk_frame_rx_check.argtypes = [P(_Rx), ctypes.c_int, ctypes.c_uint8]
        L.gk_frame_pack.argtypes = [P(_Tx), ctypes.c_int, rt, rt, ctypes.c_uint8, P(_CanFrame)]
        L.gk_frame_pack_status.argtypes = [P(_Tx), P(_Status), P(_CanFrame)]
        L.gk_frame_unpack.argtypes = [P(_Rx), P(_CanFrame), P(D)]
        L.gk_frame_unpack_status.argtypes = [P(_Rx), P(_CanFrame), P(_Status)]
        L.gk_frame_signal_range.argtypes = [ctypes.c_int, ctypes.c_int, P(rt), P(rt), P(rt)]
        L.gk_frame_cond_of.restype = ctypes.c_uint8
        L.gk_frame_cond_of.argtypes = [ctypes.c_int]
        for fn in ("gk_frame_tx_init", "gk_frame_rx_init", "gk_frame_rx_reset",
                   "gk_frame_rx_check", "gk_frame_pack", "gk_frame_pack_status",
                   "gk_frame_unpack", "gk_frame_unpack_status", "gk_frame_signal_range"):
            getattr(L, fn).restype = ctypes.c_int
        _PROTO[real] = (D,)
    return L


@dataclass
class CanFrame:
    id: int
    data: bytes
    dlc: int = 8
    extended: bool = False


def crc8_j1850(data: bytes, real: str = "double") -> int:
    return int(lib(real).gk_crc8_j1850(bytes(data), len(data)))


def signal_range(type_: str, sig: int, real: str = "double") -> tuple[float, float, float]:
    L = lib(real)
    rt = binding.real_ctype(real)
    mn, mx, sc = rt(), rt(), rt()
    st = L.gk_frame_signal_range(TYPES.index(type_), sig, ctypes.byref(mn), ctypes.byref(mx),
                                 ctypes.byref(sc))
    if st != 0:
        raise ValueError(f"no signal {sig} in {type_}")
    return mn.value, mx.value, sc.value


def cond_of(status: int, real: str = "double") -> int:
    return int(lib(real).gk_frame_cond_of(int(status)))


class FrameCodec:
    """One C transmitter (alive counters) and one C receiver (counter check)."""

    def __init__(self, real: str = "double", max_delta: int = 7):
        self.real = real
        self._L = lib(real)
        self._D = _PROTO[real][0]
        self._tx = _Tx()
        self._rx = _Rx()
        if self._L.gk_frame_tx_init(ctypes.byref(self._tx)) != 0:
            raise RuntimeError("gk_frame_tx_init failed")
        if self._L.gk_frame_rx_init(ctypes.byref(self._rx), max_delta) != 0:
            raise ValueError(f"max_delta {max_delta} rejected")

    @staticmethod
    def _frame(f: _CanFrame) -> CanFrame:
        return CanFrame(int(f.id), bytes(f.data), int(f.dlc), bool(f.extended))

    def pack(self, type_: str, a: float, b: float, flags: int = 0) -> tuple[int, CanFrame | None]:
        f = _CanFrame()
        st = self._L.gk_frame_pack(ctypes.byref(self._tx), TYPES.index(type_), a, b, flags,
                                   ctypes.byref(f))
        return st, (self._frame(f) if st >= 0 else None)

    def pack_status(self, source: int, last_status: int, cond: int, err_count: int,
                    warn_count: int) -> tuple[int, CanFrame | None]:
        s = _Status(0, source, last_status, cond, err_count, warn_count)
        f = _CanFrame()
        st = self._L.gk_frame_pack_status(ctypes.byref(self._tx), ctypes.byref(s),
                                          ctypes.byref(f))
        return st, (self._frame(f) if st >= 0 else None)

    @staticmethod
    def _cframe(can_id: int, data: bytes, extended: bool) -> _CanFrame:
        f = _CanFrame()
        f.id = can_id
        f.extended = 1 if extended else 0
        f.dlc = len(data)
        for i, byte in enumerate(bytes(data)[:8]):
            f.data[i] = byte
        return f

    def unpack(self, can_id: int, data: bytes, extended: bool = False,
               check_counter: bool = True) -> tuple[int, dict | None]:
        """Decode a frame of any type; returns (gk_status, dict or None)."""
        f = self._cframe(can_id, data, extended)
        rx = ctypes.byref(self._rx) if check_counter else None
        if can_id == IDS["status"] and not extended:
            s = _Status()
            st = self._L.gk_frame_unpack_status(rx, ctypes.byref(f), ctypes.byref(s))
            if st not in (0, STATUS["E_COUNTER"]):
                return st, None
            out = {"type": "status", "counter": s.counter, "source": s.source,
                   "last_status": s.last_status, "cond": s.cond, "err_count": s.err_count,
                   "warn_count": s.warn_count}
        else:
            d = self._D()
            st = self._L.gk_frame_unpack(rx, ctypes.byref(f), ctypes.byref(d))
            if st not in (0, STATUS["E_COUNTER"]):
                return st, None
            out = {"type": TYPES[d.type], "counter": d.counter, "flags": d.flags,
                   "a": d.a, "b": d.b}
        if check_counter:
            out["seq"] = SEQ[self._rx.seq]
            out["lost"] = int(self._rx.lost)
        return st, out
