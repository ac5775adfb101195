"""End-to-end protection of the gyrokit frames, in pure Python (independent of the C code).

CRC-8/SAE-J1850: polynomial x^8+x^4+x^3+x^2+1 (0x1D), init 0xFF, not reflected,
final xor 0xFF; check("123456789") = 0x4B. A frame's CRC (byte 0) covers
id_lo, id_hi, data[1..7] (AUTOSAR E2E profile 1 style, data ID = 11-bit CAN ID).
Alive counter: low nibble of byte 1, +1 mod 16 per frame of the same ID.
"""

from __future__ import annotations

from dataclasses import dataclass, field


def _make_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return tuple(table)


_TABLE = _make_table()


def crc8_j1850(data: bytes, init: int = 0xFF, xorout: int = 0xFF) -> int:
    crc = init
    for byte in bytes(data):
        crc = _TABLE[crc ^ byte]
    return crc ^ xorout


def frame_crc(can_id: int, data: bytes) -> int:
    """CRC byte of a gyrokit frame (data must have 8 bytes; byte 0 is not covered)."""
    return crc8_j1850(bytes([can_id & 0xFF, (can_id >> 8) & 0xFF]) + bytes(data[1:8]))


def seal(can_id: int, data: bytes) -> bytes:
    """Return data with byte 0 replaced by the frame CRC."""
    d = bytearray(data)
    d[0] = frame_crc(can_id, bytes(d))
    return bytes(d)


@dataclass
class CounterStats:
    """Per-ID counter bookkeeping with the same delta rule as the C receiver."""

    max_delta: int = 7
    last: dict[int, int] = field(default_factory=dict)
    ok: int = 0
    lost: int = 0
    repeated: int = 0
    reordered: int = 0

    def check(self, can_id: int, counter: int) -> str:
        if can_id not in self.last:
            self.last[can_id] = counter
            self.ok += 1
            return "first"
        delta = (counter - self.last[can_id]) & 0x0F
        if delta == 1:
            self.last[can_id] = counter
            self.ok += 1
            return "ok"
        if delta == 0:
            self.repeated += 1
            return "repeated"
        if delta <= self.max_delta:
            self.last[can_id] = counter
            self.lost += delta - 1
            return "lost"
        self.reordered += 1
        return "reordered"
