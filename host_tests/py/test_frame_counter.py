"""The C receiver's counter verdicts equal the independent Python rule (gyrosim.can.e2e) on
seeded random streams with dropped, repeated, swapped and corrupted frames."""

import random

import pytest

from gyrosim import binding
from gyrosim.can import c as cf, e2e

S = binding.status_codes("double")


def faulty_stream(rng, n=600):
    """Frames of three IDs interleaved, then faults injected."""
    codec = cf.FrameCodec("double")
    frames = []
    for i in range(n):
        t = ("tfg_rate", "fm_rate", "cvg_wave")[i % 3]
        st, fr = codec.pack(t, rng.uniform(-100, 100), rng.uniform(-1, 1))
        frames.append(fr)
    out = []
    i = 0
    while i < len(frames):
        r = rng.random()
        if r < 0.05:
            i += 1 + rng.randrange(12)          # drop a run (also long ones: aliasing)
            continue
        if r < 0.08:
            out.append(frames[i])               # duplicate
        if r < 0.11 and i + 3 < len(frames):
            out.extend([frames[i + 3], frames[i]])  # the same ID's next frame overtakes
            i += 1
            continue
        if r < 0.13:
            d = bytearray(frames[i].data)
            d[rng.randrange(8)] ^= 1 << rng.randrange(8)
            out.append(cf.CanFrame(frames[i].id, bytes(d)))
            i += 1
            continue
        out.append(frames[i])
        i += 1
    return out


@pytest.mark.parametrize("seed", range(5))
def test_c_and_python_counter_verdicts_agree(seed):
    rng = random.Random(seed)
    stream = faulty_stream(rng)
    codec = cf.FrameCodec("double", max_delta=7)
    py = e2e.CounterStats(max_delta=7)
    kinds = set()
    for fr in stream:
        st, d = codec.unpack(fr.id, fr.data)
        crc_ok = e2e.frame_crc(fr.id, fr.data) == fr.data[0]
        if not crc_ok:
            assert st == S["GK_E_CRC"]
            continue
        verdict = py.check(fr.id, fr.data[1] & 0x0F)
        kinds.add(verdict)
        assert d is not None and d["e2e"] == verdict, (fr, d, verdict)
        assert st == (0 if verdict in ("initial", "ok") else S["GK_E_COUNTER"])
        if verdict == "oksomelost":
            assert d["lost"] >= 1
    # every verdict kind occurred, so the comparison covered them all
    assert {"ok", "oksomelost", "repeated", "wrongsequence"} <= kinds
