"""End-to-end protection of the gyrokit frames, in pure Python (independent of the C code).

AUTOSAR E2E profile 2 header at offset 0: byte 0 = CRC-8H2F (polynomial 0x2F, init 0xFF, not
reflected, final xor 0xFF; check("123456789") = 0xDF) over bytes 1..7 followed by one data ID
byte, DataIDList[counter]; counter = low nibble of byte 1, +1 mod 16 per frame of the same ID.
Default data ID lists (frame.h): (0x20 * (type + 1)) XOR F(counter), F the XOR of 0x06, 0x03,
0x0A, 0x11 over the counter's set bits 0..3.

``ReceiverModel`` is the reference of the C receiver's checks: the E2E profile 2 check statuses
and the deadline monitoring by time (expected period per ID; late_pct).
"""

from __future__ import annotations

from dataclasses import dataclass, field

# Frame IDs in gk_frame_type order (frame.h's table, written again here on purpose).
TYPE_IDS = (0x110, 0x120, 0x121, 0x130, 0x131, 0x1F0)
_CTR_PART = (0x06, 0x03, 0x0A, 0x11)


def _make_table(poly: int) -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ poly) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return tuple(table)


_TABLE = _make_table(0x2F)
_TABLE_J1850 = _make_table(0x1D)


def crc8_h2f(data: bytes, init: int = 0xFF, xorout: int = 0xFF) -> int:
    crc = init
    for byte in bytes(data):
        crc = _TABLE[crc ^ byte]
    return crc ^ xorout


def crc8_j1850(data: bytes, init: int = 0xFF, xorout: int = 0xFF) -> int:
    """CRC-8/SAE-J1850 (poly 0x1D), kept for the Hamming-distance comparison only."""
    crc = init
    for byte in bytes(data):
        crc = _TABLE_J1850[crc ^ byte]
    return crc ^ xorout


def default_data_id(type_index: int, counter: int) -> int:
    v = 0
    for k in range(4):
        if (counter >> k) & 1:
            v ^= _CTR_PART[k]
    return (0x20 * (type_index + 1)) ^ v


def data_id_list(can_id: int) -> bytes:
    """The default 16-entry DataIDList of a gyrokit frame ID (ValueError for another ID)."""
    t = TYPE_IDS.index(can_id)
    return bytes(default_data_id(t, c) for c in range(16))


def frame_crc(can_id: int, data: bytes) -> int:
    """CRC byte of a gyrokit frame (data must have 8 bytes; byte 0 is not covered)."""
    d = bytes(data)
    return crc8_h2f(d[1:8] + bytes([data_id_list(can_id)[d[1] & 0x0F]]))


def seal(can_id: int, data: bytes) -> bytes:
    """Return data with byte 0 replaced by the frame CRC."""
    d = bytearray(data)
    d[0] = frame_crc(can_id, bytes(d))
    return bytes(d)


STATUSES = ("ok", "nonewdata", "wrongcrc", "sync", "initial", "repeated", "oksomelost",
            "wrongsequence")


@dataclass
class ReceiverModel:
    """Per-ID counter and deadline bookkeeping with the rules of the C receiver (frame.h).

    ``periods`` maps a CAN ID to its expected period in seconds (IDs absent: no deadline
    monitoring). Times are seconds of any monotonic clock."""

    max_delta: int = 7
    periods: dict[int, float] = field(default_factory=dict)
    late_pct: int = 50
    last: dict[int, int] = field(default_factory=dict)
    last_t: dict[int, float] = field(default_factory=dict)
    missed: dict[int, int] = field(default_factory=dict)
    ok: int = 0
    lost: int = 0
    repeated: int = 0
    reordered: int = 0
    deadlines_missed: int = 0
    lost_last: int = 0

    def _deadline(self, can_id: int) -> float | None:
        p = self.periods.get(can_id)
        return None if not p else p * (100 + self.late_pct) / 100.0

    def _passed(self, can_id: int, gap: float) -> int:
        d = self._deadline(can_id)
        if d is None or gap <= d:
            return 0
        return 1 + int((gap - d) // self.periods[can_id])

    def tick(self, now: float) -> list[int]:
        """IDs whose deadline passed without a new frame since the last report (NONEWDATA)."""
        late = []
        for cid, t in self.last_t.items():
            n = self._passed(cid, now - t)
            if n > self.missed.get(cid, 0):
                self.missed[cid] = n
                self.deadlines_missed += 1
                late.append(cid)
        return late

    def check(self, can_id: int, counter: int, now: float | None = None) -> str:
        """E2E status of an intact frame ("initial", "ok", "oksomelost", "repeated",
        "wrongsequence"); ``lost_last`` holds the frames lost before it."""
        self.lost_last = 0
        if can_id not in self.last:
            self.last[can_id] = counter
            if now is not None:
                self.last_t[can_id] = now
            self.missed[can_id] = 0
            self.ok += 1
            return "initial"
        delta = (counter - self.last[can_id]) & 0x0F
        passed = 0
        gap = 0.0
        if now is not None and can_id in self.last_t:
            gap = now - self.last_t[can_id]
            passed = self._passed(can_id, gap)
        if passed:
            p = self.periods[can_id]
            by_time = max(0, int(gap / p + 0.5) - 1)
            base = (delta - 1) & 0x0F
            lost = base if by_time <= base else base + 16 * ((by_time - base + 8) // 16)
            verdict = "oksomelost" if lost else "ok"
        elif delta == 1:
            lost, verdict = 0, "ok"
        elif delta == 0:
            self.repeated += 1
            return "repeated"
        elif delta <= self.max_delta:
            lost, verdict = delta - 1, "oksomelost"
        else:
            self.reordered += 1
            return "wrongsequence"
        self.last[can_id] = counter
        if now is not None:
            self.last_t[can_id] = now
        self.missed[can_id] = 0
        self.lost += lost
        self.lost_last = lost
        if verdict == "ok":
            self.ok += 1
        return verdict


# The name the bridge used before deadline monitoring existed.
CounterStats = ReceiverModel
