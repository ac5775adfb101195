"""The reference firmware application (port/cortex-m/app_tfg, `make target-app`) against the host
pipeline on the same samples.

The app runs on the emulated mps2-an386 board (Cortex-M4F, float library): int16 sense record
-> DMA halves -> gk_tfg_demod_process_i16 -> CAN frames -> candump -L log. Here the log is
decoded with the DBC (cantools) and compared with the same pipeline on the host: the float
library through cffi, the same configuration, the same half buffers, frames packed by the host
C codec. Expected: identical frames (the mixing table is computed without libm, by the same
float operations on both; the table hashes must agree).
The linearised channel (the record's per-gyro readouts -> gk_tfg_cap_linearize ->
gk_tfg_demod_process) is compared with the same pipeline on the host within 1e-4 deg/s (the
frame LSB): the capacitance inverse calls libm (newlib on the target, glibc on the host, which
may round differently by an ulp).
Skipped (with the reason) when the arm toolchain or qemu is missing."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from gyrosim import binding

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "build" / "cortex-m4f" / "app_tfg"
DBC = ROOT / "tools" / "gyrosim" / "can" / "gyrokit.dbc"
HALF = 1000
DECIM = 200
LSB = 1e-4  # deg/s, TFG_Rate / TFG_Quad in the DBC

pytestmark = pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="arm-none-eabi-gcc or qemu-system-arm not installed: the firmware app cannot run")


@pytest.fixture(scope="module")
def app_run():
    p = subprocess.run(["make", "-s", "target-app"], cwd=ROOT, capture_output=True, text=True,
                       timeout=1200)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return p.stdout


def _record_constants() -> dict[str, float]:
    out = {}
    for line in (OUT / "record.h").read_text().splitlines():
        m = re.match(r"#define (REC_\w+) ([-+0-9.eE]+)u?", line)
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


def _read_log(path: Path) -> list[tuple[float, int, bytes]]:
    rows = []
    for line in path.read_text().splitlines():
        m = re.match(r"\((\d+\.\d+)\) can0 ([0-9A-F]{3})#([0-9A-F]*)$", line)
        assert m, line
        rows.append((float(m.group(1)), int(m.group(2), 16), bytes.fromhex(m.group(3))))
    return rows


def _host_frame(codec, rate: float, quad: float, warn: bool):
    """The host side of pack_rate_frame() in app_main.c (the one frame-codec call)."""
    from gyrosim.can import c as can_c
    st, fr = codec.pack("tfg_rate", rate, quad, can_c.FLAG_WARN if warn else 0)
    assert st >= 0 and fr is not None
    return fr


def _host_pipeline(rec: dict[str, float], codes: np.ndarray):
    ffi, lib = binding.load("float")
    cfg = ffi.new("gk_tfg_demod_config *")
    assert lib.gk_tfg_demod_config_default(cfg) == lib.GK_OK
    cfg.fs_hz, cfg.f0_hz, cfg.phase_rad = rec["REC_FS_HZ"], rec["REC_F0_HZ"], rec["REC_PHASE_RAD"]
    cfg.cutoff_hz, cfg.order, cfg.decim, cfg.scale = 100.0, 4, DECIM, rec["REC_SCALE"]
    work = ffi.new("gk_real[]", 2 * 200 + 2)
    cfg.work, cfg.work_len = work, 2 * 200 + 2
    d = ffi.new("gk_tfg_demod *")
    assert lib.gk_tfg_demod_init(d, cfg) == lib.GK_OK
    th = 2166136261
    for byte in bytes(ffi.buffer(work)):
        th = ((th ^ byte) * 16777619) & 0xFFFFFFFF
    adc = ffi.new("gk_tfg_adc *")
    lib.gk_tfg_adc_default(adc)
    adc.scale, adc.offset = rec["REC_ADC_LSB"], rec["REC_ADC_OFFSET"]
    nper = HALF // DECIM
    rate = ffi.new("gk_real[]", nper)
    quad = ffi.new("gk_real[]", nper)
    out = ffi.new("gk_tfg_demod_out *")
    res = []
    buf = np.ascontiguousarray(codes, dtype=np.int16)
    for h in range(codes.size // HALF):
        out.rate, out.quad, out.cap = rate, quad, nper
        x = ffi.cast("int16_t *", ffi.from_buffer(buf)) + h * HALF
        st = lib.gk_tfg_demod_process_i16(d, x, HALF, adc, out)
        assert st in (lib.GK_OK, lib.GK_W_NOT_SETTLED)
        for k in range(out.n_out):
            res.append((float(rate[k]), float(quad[k]), k < out.settled_from))
    return res, th


def test_app_log_matches_host_pipeline(app_run):
    import cantools
    from gyrosim.can import c as can_c

    assert "alias rejection 42." in app_run and "table path" in app_run
    m = re.search(r"load on a 168 MHz Cortex-M4 at one instruction per cycle \(assumed\): "
                  r"([0-9.]+) %", app_run)
    assert m and 0.0 < float(m.group(1)) < 10.0, app_run
    assert re.search(r"instructions per second of signal", app_run)
    rec = _record_constants()
    codes = np.fromfile(OUT / "record.i16", dtype="<i2")
    assert codes.size == int(rec["REC_N"])
    log = _read_log(OUT / "candump.log")
    host, host_hash = _host_pipeline(rec, codes)
    target_hash = int(re.search(r"table hash ([0-9a-f]{8})", app_run).group(1), 16)
    assert len(log) == len(host) == codes.size // DECIM

    db = cantools.database.load_file(str(DBC))
    codec = can_c.FrameCodec("float")
    identical, worst = 0, 0.0
    for k, ((t, cid, data), (r, q, unsettled)) in enumerate(zip(log, host)):
        assert t == pytest.approx((k + 1) * DECIM / rec["REC_FS_HZ"], abs=1e-6)
        fr = _host_frame(codec, r, q, unsettled)
        assert cid == fr.id
        identical += data == bytes(fr.data[:fr.dlc])
        sig = db.decode_message(cid, data)
        ref = db.decode_message(fr.id, bytes(fr.data[:fr.dlc]))
        assert sig["TFG_Warn"] == (1 if unsettled else 0) == ref["TFG_Warn"]
        assert sig["TFG_Counter"] == ref["TFG_Counter"]
        for name in ("TFG_Rate", "TFG_Quad"):
            worst = max(worst, abs(sig[name] - ref[name]))
    # identical frames, or (libm rounding of the table, see the module docstring) within 1 LSB;
    # a difference must come with different mixing tables (the stated reason)
    assert target_hash == host_hash
    assert identical == len(log), (identical, len(log), worst)
    # the plant's rate (100 deg/s) after settling, outside and inside the vibration burst
    rates = np.array([db.decode_message(c, d)["TFG_Rate"] for _, c, d in log])
    assert abs(np.mean(rates[60:100]) - 100.0) < 0.5
    print(f"app log vs host: {identical}/{len(log)} frames identical, worst |diff| {worst:g} deg/s,"
          f" table hash target {target_hash:08x} host {host_hash:08x}")


def _host_linearised(rec: dict[str, float], codes_lr: np.ndarray):
    """The linearised channel of app_main.c on the host (float library through cffi)."""
    ffi, lib = binding.load("float")
    cc = ffi.new("gk_tfg_cap_config *")
    assert lib.gk_tfg_cap_config_default(cc) == lib.GK_OK
    cc.eps_as, cc.d1_m, cc.d2_m = rec["REC_EPS_AS"], rec["REC_D1_M"], rec["REC_D2_M"]
    cap = ffi.new("gk_tfg_cap *")
    assert lib.gk_tfg_cap_init(cap, cc) == lib.GK_OK
    # the app's fast-path range: the end codes' |v|/d1 (exact inverse, float), 1 % margin
    f32 = np.float32
    lsb, off = f32(rec["REC_LR_LSB"]), f32(rec["REC_LR_OFFSET"])
    v_end = ffi.new("gk_real *")
    ends = []
    for code in (-32768, 32767):
        assert lib.gk_tfg_cap_invert(cap, float(lsb * (f32(code) - off)), v_end) == lib.GK_OK
        ends.append(abs(f32(v_end[0])))
    xm = f32(max(ends) / f32(cc.d1_m) * f32(1.01))
    cc.fast_range = float(min(xm, f32(0.5)))
    assert lib.gk_tfg_cap_init(cap, cc) == lib.GK_OK
    cfg = ffi.new("gk_tfg_demod_config *")
    assert lib.gk_tfg_demod_config_default(cfg) == lib.GK_OK
    cfg.fs_hz, cfg.f0_hz = rec["REC_FS_HZ"], rec["REC_F0_HZ"]
    cfg.phase_rad, cfg.scale = rec["REC_LIN_PHASE_RAD"], rec["REC_LIN_SCALE"]
    cfg.cutoff_hz, cfg.order, cfg.decim = 100.0, 4, DECIM
    work = ffi.new("gk_real[]", 2 * 200 + 2)
    cfg.work, cfg.work_len = work, 2 * 200 + 2
    d = ffi.new("gk_tfg_demod *")
    assert lib.gk_tfg_demod_init(d, cfg) == lib.GK_OK
    # the app's conversion in float: LSB * (code - offset), both rounded to float first
    lr = (lsb * (codes_lr.astype(np.float32) - off)).astype(np.float32)
    x = ffi.new("gk_real[]", HALF)
    v = ffi.new("gk_real *")
    nper = HALF // DECIM
    rate = ffi.new("gk_real[]", nper)
    quad = ffi.new("gk_real[]", nper)
    out = ffi.new("gk_tfg_demod_out *")
    res = []
    for h in range(lr.shape[0] // HALF):
        for j in range(HALF):
            li, ri = lr[h * HALF + j]
            assert lib.gk_tfg_cap_linearize(cap, float(li), float(ri), v) == lib.GK_OK
            x[j] = v[0]
        out.rate, out.quad, out.cap = rate, quad, nper
        st = lib.gk_tfg_demod_process(d, x, HALF, out)
        assert st in (lib.GK_OK, lib.GK_W_NOT_SETTLED)
        res.extend((float(rate[k]), float(quad[k])) for k in range(out.n_out))
    return res


def test_app_linearised_channel_matches_host(app_run):
    m = re.search(r"linearised channel: 300 outputs, 0 errors, ([0-9.]+) instructions per input "
                  r"sample", app_run)
    assert m, app_run
    # fast path of gk_tfg_cap_linearize over the converter's range (3 terms) plus the
    # demodulator: 121.2 measured, guard with the budget rule's 10 % (budgets.txt)
    assert float(m.group(1)) <= 140.0, m.group(1)
    rec = _record_constants()
    codes_lr = np.fromfile(OUT / "record_lr.i16", dtype="<i2").reshape(-1, 2)
    assert codes_lr.shape[0] == int(rec["REC_N"])
    rows = [line.split() for line in (OUT / "lin.txt").read_text().splitlines()]
    got = np.array([[float(r[1]), float(r[2])] for r in rows])
    assert [int(r[0]) for r in rows] == list(range(len(rows)))
    host = np.array(_host_linearised(rec, codes_lr))
    assert got.shape == host.shape == (int(rec["REC_N"]) // DECIM, 2)
    worst = float(np.max(np.abs(got - host)))
    assert worst <= LSB, worst
    # the plant's rate (100 deg/s) after settling, outside and inside the vibration burst
    assert abs(np.mean(got[60:100, 0]) - 100.0) < 0.5
    print(f"linearised channel vs host: worst |diff| {worst:g} deg/s")
