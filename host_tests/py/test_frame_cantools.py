"""C frame codec vs cantools with the DBC: identical bits both ways.

For every frame type, seeded random physical values (inside the range, at the
limits, negative, zero, and beyond the range) are packed by the C library; the
same values, clamped to the DBC range, are encoded by cantools with the counter
the C transmitter must have used and the CRC computed in Python
(gyrosim.can.e2e, an independent table-driven implementation). The bytes must
be identical, and cantools' decode of the C bytes must equal the C decode exactly
(double build) or within one LSB (float build: value/scale in float can move the
rounding by one LSB).
"""

import random

import pytest

from gyrosim import binding
from gyrosim.can import c as cf, e2e, load_dbc

DB = load_dbc()
S = binding.status_codes("double")
DATA_TYPES = [t for t in cf.TYPES if t != "status"]
N_RANDOM = 400


def crc8_polydiv(data: bytes, poly: int = 0x12F) -> int:
    """Reference CRC-8 (init 0xFF, xorout 0xFF) by polynomial division (no table, no loop
    over shifts); poly with its x^8 term: 0x12F CRC-8H2F, 0x11D SAE-J1850."""
    if not data:
        return 0xFF ^ 0xFF
    n = len(data)
    m = int.from_bytes(data, "big") ^ (0xFF << (8 * n - 8))
    v = m << 8
    while v.bit_length() > 8:
        v ^= poly << (v.bit_length() - 9)
    return v ^ 0xFF


def test_python_crc_check_values():
    assert e2e.crc8_h2f(b"123456789") == 0xDF
    assert crc8_polydiv(b"123456789") == 0xDF
    assert e2e.crc8_j1850(b"123456789") == 0x4B == crc8_polydiv(b"123456789", 0x11D)
    rng = random.Random(7)
    for _ in range(300):
        d = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 12)))
        assert e2e.crc8_h2f(d) == crc8_polydiv(d)


@pytest.mark.parametrize("real", binding.REALS)
def test_c_crc_matches_python(real):
    rng = random.Random(11)
    for _ in range(300):
        d = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 12)))
        assert cf.crc8_h2f(d, real) == crc8_polydiv(d)
    for t in cf.TYPES:
        assert cf.data_id_list(t, real) == e2e.data_id_list(cf.IDS[t])


def _signals(msg):
    """(crc, counter, [sat_a, sat_b, warn, err], a, b) signal objects of a data message."""
    s = msg.signals
    return s[0], s[1], s[2:6], s[6], s[7]


def _values(sig, rng):
    lo, hi, sc = sig.minimum, sig.maximum, sig.scale
    span = hi - lo
    vals = [lo, hi, 0.0, sc, -sc if lo < 0 else 0.0, lo + sc, hi - sc, hi + 0.4 * sc,
            hi + 0.5 * sc, hi + 0.6 * sc, lo - 0.4 * sc, lo - 0.6 * sc, hi * 1.5, lo - span,
            1e30, -1e30, 2.5 * sc, 3.5 * sc, -2.5 * sc]
    for _ in range(N_RANDOM):
        r = rng.random()
        if r < 0.7:
            vals.append(rng.uniform(lo, hi))
        elif r < 0.85:
            vals.append(rng.uniform(lo - 0.3 * span, hi + 0.3 * span))
        else:  # small values, many negative
            vals.append(rng.uniform(-1000, 1000) * sc)
    rng.shuffle(vals)
    return vals


def _expected(sig, v):
    """Physical value cantools must be given and the saturation flag, from the DBC alone."""
    raw = round(v / sig.scale)
    rmin = -(1 << (sig.length - 1)) if sig.is_signed else 0
    rmax = (1 << (sig.length - 1)) - 1 if sig.is_signed else (1 << sig.length) - 1
    sat = raw < rmin or raw > rmax
    return min(max(v, sig.minimum), sig.maximum), sat


@pytest.mark.parametrize("type_", DATA_TYPES)
def test_pack_bit_identical_to_cantools_double(type_):
    msg = DB.get_message_by_name(cf.MESSAGE[type_])
    assert msg.frame_id == cf.IDS[type_] and msg.length == 8
    crc_s, ctr_s, flag_s, sa, sb = _signals(msg)
    rng = random.Random(hash(type_) & 0xFFFF)
    codec = cf.FrameCodec("double")
    va, vb = _values(sa, rng), _values(sb, rng)
    n_sat = 0
    for i, (a, b) in enumerate(zip(va, vb)):
        user_flags = rng.choice([0, cf.FLAG_WARN, cf.FLAG_ERR, cf.FLAG_WARN | cf.FLAG_ERR])
        if type_ == "fm_freq":
            a = abs(a)           # f1 is an unsigned integer of mHz in the API
        ea, sat_a = _expected(sa, a)
        eb, sat_b = _expected(sb, b)
        if type_ == "fm_freq":   # integer path: f1 in mHz, split in 1e-5 Hz
            st, fr = codec.pack_fm_freq_raw(min(round(a / sa.scale), 0xFFFFFFFF), max(min(round(b / sb.scale), 2**31 - 1), -2**31), user_flags)
        else:
            st, fr = codec.pack(type_, a, b, user_flags)
        n_sat += sat_a or sat_b
        assert st == (S["GK_W_SATURATED"] if (sat_a or sat_b) else 0), (a, b)
        values = {crc_s.name: 0, ctr_s.name: i % 16, sa.name: ea, sb.name: eb,
                  flag_s[0].name: int(sat_a), flag_s[1].name: int(sat_b),
                  flag_s[2].name: int(bool(user_flags & cf.FLAG_WARN)),
                  flag_s[3].name: int(bool(user_flags & cf.FLAG_ERR))}
        for extra in msg.signals[8:]:
            values[extra.name] = 0
        ref = e2e.seal(msg.frame_id, DB.encode_message(msg.frame_id, values, strict=True))
        assert fr.data == ref, f"{type_} a={a!r} b={b!r}: C {fr.data.hex()} cantools {ref.hex()}"
        # decode both ways: cantools on the C bytes equals the C decode, bit for bit
        dec = DB.decode_message(msg.frame_id, fr.data, decode_choices=False)
        st2, cdec = codec.unpack(fr.id, fr.data)
        assert st2 == 0 and cdec["e2e"] in ("initial", "ok")
        assert dec[sa.name] == cdec["a"] and dec[sb.name] == cdec["b"], (a, b)
        assert dec[crc_s.name] == e2e.frame_crc(fr.id, fr.data)
        assert dec[ctr_s.name] == cdec["counter"] == i % 16
        assert cdec["flags"] == (dec[flag_s[0].name] | dec[flag_s[1].name] << 1
                                 | dec[flag_s[2].name] << 2 | dec[flag_s[3].name] << 3)
    assert n_sat > 20  # the saturation path was exercised


@pytest.mark.parametrize("type_", DATA_TYPES)
def test_pack_within_one_lsb_float(type_):
    msg = DB.get_message_by_name(cf.MESSAGE[type_])
    crc_s, ctr_s, flag_s, sa, sb = _signals(msg)
    rng = random.Random(5)
    codec = cf.FrameCodec("float")
    import numpy as np

    for a, b in zip(_values(sa, rng), _values(sb, rng)):
        a32, b32 = float(np.float32(a)), float(np.float32(b))
        if type_ == "fm_freq":
            continue   # packed from integers (exact in both builds): test_fm_freq_*
        st, fr = codec.pack(type_, a32, b32)
        assert st in (0, S["GK_W_SATURATED"])
        dec = DB.decode_message(msg.frame_id, fr.data, decode_choices=False, scaling=False)
        assert dec[crc_s.name] == e2e.frame_crc(fr.id, fr.data)
        for sig, v in ((sa, a32), (sb, b32)):
            ev, _ = _expected(sig, v)
            assert abs(dec[sig.name] - round(ev / sig.scale)) <= 1, (sig.name, v)


def test_status_bit_identical_to_cantools():
    msg = DB.get_message_by_name("GK_STATUS")
    rng = random.Random(3)
    codec = cf.FrameCodec("double")
    names = ["ST_Saturated", "ST_DeadZone", "ST_Critical", "ST_NotSettled", "ST_Reserved4",
             "ST_NotInit", "ST_Input"]
    for i in range(300):
        src, last = rng.randrange(16), rng.randrange(-128, 128)
        cond, ec, wc = rng.randrange(128) & ~0x10, rng.choice([0, 65535, rng.randrange(65536)]), \
            rng.randrange(65536)
        st, fr = codec.pack_status(src, last, cond, ec, wc)
        assert st == 0
        values = {"ST_Crc": 0, "ST_Counter": i % 16, "ST_Source": src, "ST_LastStatus": last,
                  "ST_Reserved7": 0, "ST_ErrCount": ec, "ST_WarnCount": wc}
        values.update({n: (cond >> k) & 1 for k, n in enumerate(names)})
        ref = e2e.seal(msg.frame_id, DB.encode_message("GK_STATUS", values, strict=True))
        assert fr.data == ref
        st2, d = codec.unpack(fr.id, fr.data)
        assert st2 == 0 and (d["source"], d["last_status"], d["cond"], d["err_count"],
                             d["warn_count"]) == (src, last, cond, ec, wc)


def test_unpack_error_codes_through_binding():
    codec = cf.FrameCodec("double")
    st, fr = codec.pack("tfg_rate", 100.0, 1.0)
    bad_crc = bytes([fr.data[0] ^ 0x80]) + fr.data[1:]
    assert codec.unpack(fr.id, bad_crc)[0] == S["GK_E_CRC"]
    assert codec.unpack(fr.id, fr.data[:7])[0] == S["GK_E_DLC"]
    assert codec.unpack(0x7FF, fr.data)[0] == S["GK_E_ID"]
    assert codec.unpack(fr.id, fr.data, extended=True)[0] == S["GK_E_ID"]
    assert codec.unpack(fr.id, fr.data)[0] == 0
    st, d = codec.unpack(fr.id, fr.data)
    assert st == S["GK_E_COUNTER"] and d["e2e"] == "repeated" and d["a"] == 100.0
    # a frame sealed by the Python CRC is accepted by C: the two agree on the definition
    forged = e2e.seal(fr.id, bytes([0, 0x01]) + fr.data[2:])
    st, d = codec.unpack(fr.id, forged)
    assert st == 0 and d["e2e"] == "ok" and d["counter"] == 1


def test_dbc_status_names_are_the_headers():
    """The DBC's ST_LastStatus value table is exactly the header's gk_status enum."""
    msg = DB.get_message_by_name("GK_STATUS")
    table = {int(k): str(v) for k, v in msg.get_signal_by_name("ST_LastStatus").choices.items()}
    assert table == {v: k[len("GK_"):] for k, v in S.items()}


def test_dbc_condition_bits_are_the_headers():
    """Each gk_frame_cond bit is the DBC signal of that name at bit 24 + its position; the
    reserved bits are reserved in the DBC and rejected by pack; gk_frame_cond_of never sets
    them and maps GK_E_NOT_INIT to the not-initialised bit."""
    ffi, lib = binding.load("double")
    msg = DB.get_message_by_name("GK_STATUS")
    by_start = {sg.start: sg.name for sg in msg.signals if sg.length == 1}
    want = {"SATURATED": "ST_Saturated", "DEAD_ZONE": "ST_DeadZone", "CRITICAL": "ST_Critical",
            "NOT_SETTLED": "ST_NotSettled", "NOT_INIT": "ST_NotInit", "INPUT": "ST_Input"}
    conds = {k[len("GK_FRAME_COND_"):]: v for k, v in ffi.typeof("gk_frame_cond").relements.items()}
    assert set(conds) == set(want) | {"RESERVED"}
    for name, sig in want.items():
        bit = conds[name].bit_length() - 1
        assert conds[name] == 1 << bit and by_start[24 + bit] == sig
    reserved = [b for b in range(8) if conds["RESERVED"] >> b & 1]
    assert reserved == [4, 7]
    assert [by_start[24 + b] for b in reserved] == ["ST_Reserved4", "ST_Reserved7"]
    codec = cf.FrameCodec("double")
    for b in reserved:
        assert codec.pack_status(1, 0, 1 << b, 0, 0)[0] == S["GK_E_RANGE"]
    for code in range(-40, 41):
        assert cf.cond_of(code) & conds["RESERVED"] == 0
    assert cf.cond_of(S["GK_E_NOT_INIT"]) == conds["NOT_INIT"]


def test_check_order_kind_before_dlc_through_binding():
    """A status frame with DLC 7 handed to the data unpack is an ID error (wrong kind), not a
    DLC error; a data frame with DLC 7 and a broken CRC is a DLC error."""
    ffi, lib = binding.load("double")
    codec = cf.FrameCodec("double")
    _, sf = codec.pack_status(2, 0, 0, 0, 0)
    _, df = codec.pack("fm_rate", 1.0, 0.5)
    f = ffi.new("gk_can_frame *")
    d = ffi.new("gk_frame_data *")
    s = ffi.new("gk_frame_status *")
    f.id, f.dlc = sf.id, 7
    ffi.memmove(f.data, sf.data, 8)
    assert lib.gk_frame_unpack(ffi.NULL, f, d) == lib.GK_E_ID
    f.id = df.id
    ffi.memmove(f.data, bytes([df.data[0] ^ 1]) + df.data[1:], 8)
    assert lib.gk_frame_unpack(ffi.NULL, f, d) == lib.GK_E_DLC
    assert lib.gk_frame_unpack_status(ffi.NULL, f, s) == lib.GK_E_ID
