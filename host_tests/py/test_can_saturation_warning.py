"""The bridge warns when a stream saturates a frame signal: one stderr line per signal (the
first time), the count per signal at the end; native frames by their SAT flags, J1939 frames
by the codec's GK_W_SATURATED."""

import io

from gyrosim.can import bridge, c as cf
from gyrosim.can.firmware import Tick


def _native_ticks(n):
    codec = cf.FrameCodec("double")
    for k in range(n):
        # TFG rate beyond +838.86 deg/s on even ticks, quadrature always inside
        st, fr = codec.pack("tfg_rate", 900.0 if k % 2 == 0 else 10.0, 1.0)
        st2, fr2 = codec.pack("cvg_amp", 0.5, -9.0 if k == 3 else 0.0)
        yield Tick(k * 1e-3, [(fr.id, fr.data), (fr2.id, fr2.data)], {"rate": 900.0})


def test_native_saturation_warned_once_per_signal_and_counted():
    out = io.StringIO()
    w = bridge.SaturationWatch(out)
    ticks = list(w.watch(_native_ticks(10)))
    assert len(ticks) == 10
    lines = out.getvalue().splitlines()
    assert len(lines) == 2  # TFG_Rate once, CVA_Quad once
    assert "TFG_Rate" in lines[0] and "-838.8608 .. 838.8607 deg/s" in lines[0]
    assert "t = 0.0000 s" in lines[0]
    assert "CVA_Quad" in lines[1] and "t = 0.0030 s" in lines[1]
    w.summary()
    last = out.getvalue().splitlines()[-1]
    assert last == "warning: saturated signals: CVA_Quad in 1 frames, TFG_Rate in 5 frames"


def test_no_warning_without_saturation():
    out = io.StringIO()
    w = bridge.SaturationWatch(out)
    codec = cf.FrameCodec("double")
    st, fr = codec.pack("tfg_rate", 838.86, -838.86)
    list(w.watch([Tick(0.0, [(fr.id, fr.data)], {})]))
    w.summary()
    assert out.getvalue() == ""


def test_j1939_saturation_warned():
    out = io.StringIO()
    w = bridge.SaturationWatch(out)
    jc = cf.J1939Codec("double", fields=("roll",))
    src = [Tick(k * 0.01, [], {"rate": r}) for k, r in enumerate([0.0, 260.0, -300.0, 5.0])]
    frames = list(bridge.j1939_ticks(src, jc, w))
    assert len(frames) == 4
    w.summary()
    lines = out.getvalue().splitlines()
    assert len(lines) == 2
    assert "ARI_RollRate" in lines[0] and "t = 0.0100 s" in lines[0]
    assert lines[1] == "warning: saturated signals: ARI_RollRate in 2 frames"
