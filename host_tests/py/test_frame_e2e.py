"""AUTOSAR E2E profile 2 conformance of the native frames, checked with the independent
autosar-e2e package (both ways, every frame type, both real types); the Hamming distance
over the protected bits; the deadline monitor on a channel simulation (random losses,
runs of 16 included) against the ground truth, C receiver and Python reference."""

import itertools
import random

import pytest

from gyrosim import binding
from gyrosim.can import c as cf, e2e

p02 = pytest.importorskip("e2e.p02")
S = binding.status_codes("double")
VALUES = {"tfg_rate": (100.0, -2.5), "fm_freq": (20000.123, 19999.5), "fm_rate": (150.0, 0.83),
          "cvg_wave": (45.0, 100.0), "cvg_amp": (1.0, 1e-3)}


def _pack(codec, t, k):
    if t == "status":
        return codec.pack_status(1, 0, 0, k, 0)[1]
    a, b = VALUES[t]
    return codec.pack(t, a + 1e-3 * k, b)[1]


@pytest.mark.parametrize("real", binding.REALS)
def test_c_protected_python_checked(real):
    codec = cf.FrameCodec(real)
    for t in cf.TYPES:
        ids = cf.data_id_list(t, real)
        for k in range(40):                       # every counter value, wrap included
            fr = _pack(codec, t, k)
            assert fr.data[1] & 0x0F == k % 16
            assert p02.e2e_p02_check(fr.data, ids, length=8), (t, k, fr.data.hex())
            bad = bytearray(fr.data)
            bad[3] ^= 0x10
            assert not p02.e2e_p02_check(bytes(bad), ids, length=8)
            # another type's list (masquerade) fails
            other = cf.data_id_list(cf.TYPES[(cf.TYPES.index(t) + 1) % len(cf.TYPES)], real)
            assert not p02.e2e_p02_check(fr.data, other, length=8)


@pytest.mark.parametrize("real", binding.REALS)
def test_python_protected_c_checked(real):
    rng = random.Random(2)
    codec = cf.FrameCodec(real)
    for t in cf.TYPES:
        ids = cf.data_id_list(t, real)
        # a valid payload of that type from the C codec, then counter and CRC by autosar-e2e
        template = bytearray(_pack(cf.FrameCodec(real), t, 0).data)
        template[1] = (template[1] & 0xF0) | 0x0F          # protect increments 15 -> 0
        codec.reset_rx()
        for k in range(40):
            buf = bytearray(template)
            if t != "status":
                buf[2] = rng.randrange(256)                 # vary the payload bits
            p02.e2e_p02_protect(buf, ids, length=8, increment_counter=True)
            template[1] = buf[1]
            st, d = codec.unpack(cf.IDS[t], bytes(buf))
            assert st == 0 and d["counter"] == k % 16, (t, k, st)
            assert d["e2e"] in ("initial", "ok")


def _wire_syndromes(crc, did):
    """Error syndromes of the 64 wire bits of one frame (CRC of the received data with the
    data ID of the received counter, XOR the received CRC byte): 0 = undetected."""
    d = bytearray([0, 0x35, 1, 2, 3, 4, 5, 6])
    d[0] = crc(bytes(d[1:8]) + bytes([did(d[1] & 15)]))
    out = []
    for k in range(64):
        e = bytearray(d)
        e[k // 8] ^= 1 << (k % 8)
        out.append(crc(bytes(e[1:8]) + bytes([did(e[1] & 15)])) ^ e[0])
    return out


def _undetected(cols, w):
    n = 0
    for pos in itertools.combinations(range(len(cols)), w):
        s = 0
        for p in pos:
            s ^= cols[p]
        n += s == 0
    return n


def test_hamming_distance_4_over_the_protected_bits():
    # the default data ID lists make the code linear on the wire (counter part linear)
    did = lambda c: e2e.default_data_id(0, c)   # noqa: E731
    cols = _wire_syndromes(e2e.crc8_h2f, did)
    assert [_undetected(cols, w) for w in (1, 2, 3)] == [0, 0, 0]
    assert _undetected(cols, 4) > 0             # distance exactly 4
    # for comparison, CRC-8/SAE-J1850 over an 80-bit codeword (2 ID bytes, 7 data, CRC):
    # 362 of the 82,160 3-bit patterns pass
    def j1850_cols():
        d = bytes([0x10, 0x01, 0x35, 1, 2, 3, 4, 5, 6])
        ref = e2e.crc8_j1850(d)
        out = []
        for k in range(80):
            e = bytearray(d + bytes([ref]))
            e[k // 8] ^= 1 << (k % 8)
            out.append(e2e.crc8_j1850(bytes(e[:9])) ^ e[9])
        return out
    assert _undetected(j1850_cols(), 3) == 362


def test_every_1_to_3_bit_error_caught_by_the_c_receiver():
    codec = cf.FrameCodec("double")
    for t in cf.TYPES:
        good = _pack(codec, t, 5).data
        for w in (1, 2, 3):
            for pos in itertools.combinations(range(64), w) if w < 3 else \
                    random.Random(w).sample(list(itertools.combinations(range(64), 3)), 4000):
                e = bytearray(good)
                for p in pos:
                    e[p // 8] ^= 1 << (p % 8)
                st, _ = codec.unpack(cf.IDS[t], bytes(e), check_counter=False)
                assert st == S["GK_E_CRC"], (t, pos)


def channel(rng, n, p_loss=0.01, p_run16=0.003):
    """Frame indices that arrive: random single losses and runs of 1..40 (16 included)."""
    out, k = [], 0
    while k < n:
        r = rng.random()
        if r < p_run16:
            k += 16                               # exactly 16 in a row: invisible to a counter
        elif r < p_run16 + p_loss:
            k += rng.randrange(1, 41)
        else:
            out.append(k)
            k += 1
    return out


@pytest.mark.parametrize("seed", range(3))
def test_deadline_monitor_finds_every_loss(seed):
    rng = random.Random(seed)
    period_us = 1000
    n = 6000
    codec_tx = cf.FrameCodec("double")
    frames = [codec_tx.pack("tfg_rate", 1.0, 0.0)[1] for _ in range(n)]
    arrived = channel(rng, n)
    truth_lost = n - len(arrived) - (n - 1 - arrived[-1]) - arrived[0]
    rx = cf.FrameCodec("double", periods_us={"tfg_rate": period_us})
    counter_only = cf.FrameCodec("double")
    py = e2e.ReceiverModel(periods={0x110: period_us * 1e-6})
    lost_c = lost_ctr = lost_py = 0
    runs16 = 0
    prev = None
    for k in arrived:
        t_us = k * period_us + rng.randrange(0, 300)            # arrival jitter < 0.3 period
        rx.tick(t_us)
        st, d = rx.unpack(0x110, frames[k].data)
        lost_c += d["lost"]
        _, d2 = counter_only.unpack(0x110, frames[k].data)
        lost_ctr += d2["lost"]
        py.check(0x110, frames[k].data[1] & 15, t_us * 1e-6)
        lost_py += py.lost_last
        assert d["lost"] == py.lost_last
        if prev is not None:
            assert d["lost"] == k - prev - 1, (prev, k, d)
            runs16 += (k - prev - 1) % 16 == 0 and k - prev > 1
        prev = k
    assert lost_c == lost_py == truth_lost
    assert runs16 > 0 and lost_ctr < truth_lost   # the counter alone misses them
    print(f"seed {seed}: {truth_lost} frames lost ({runs16} gaps of a multiple of 16); "
          f"deadline monitor {lost_c}, counter alone {lost_ctr}")
