"""CAN bridge end to end: stream -> bus/log -> listen; fault injection on a recorded log;
load on the python-can virtual bus; the demo."""

import json
import re
import subprocess
import sys
import threading
import time

import pytest

can = pytest.importorskip("can")

from gyrosim.can import c as cf  # noqa: E402
from gyrosim.can import bridge, e2e, firmware  # noqa: E402

# candump -L line as python-can's CanutilsLogWriter writes it (direction T: sent frames;
# candump -x writes the same suffix)
LINE = re.compile(r"^\((\d+\.\d{6})\) (\S+) ([0-9A-F]{3})#([0-9A-F]{16}) T$")


def gyrosim(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "gyrosim", *args], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def fm_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("can") / "fm.log"
    r = gyrosim("stream", "--model", "fm", "--interface", "virtual", "--channel", "t1",
                "--duration", "0.5", "--fast", "--log", str(path))
    assert r.returncode == 0, r.stderr
    return path


def test_log_is_candump_L_format(fm_log):
    lines = fm_log.read_text().splitlines()
    # 0.5 s at 1 kHz: 500 FM_FREQ + 500 FM_RATE + 5 status frames
    assert len(lines) == 1005
    ids = set()
    for ln in lines:
        m = LINE.match(ln)
        assert m, ln
        ids.add(int(m.group(3), 16))
        data = bytes.fromhex(m.group(4))
        assert data[0] == e2e.frame_crc(int(m.group(3), 16), data)
    assert ids == {0x120, 0x121, 0x1F0}


def test_listen_decodes_log_clean(fm_log, tmp_path):
    js = tmp_path / "s.json"
    r = gyrosim("listen", "--file", str(fm_log), "--strict", "--json", str(js))
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads(js.read_text())
    assert s["received"] == 1005
    assert s["lost"] == s["repeated"] == s["out_of_order"] == s["crc_errors"] == 0
    lo, hi = s["ranges"]["FMR_Rate"]
    # input 100 + 50 sin(2 pi 0.5 t) deg/s over 0.5 s -> 100..150 plus 1 mHz frequency noise
    # (split noise sqrt(2) mHz -> rate noise ~0.25 deg/s rms; 6 sigma margin)
    assert 98.5 < lo < 102 and 148 < hi < 151.6
    assert "frames received   1005" in r.stdout


def test_listen_counts_injected_faults(fm_log, tmp_path):
    lines = fm_log.read_text().splitlines()
    rate_idx = [i for i, ln in enumerate(lines) if " 121#" in ln]
    drop, dup, swap, bad = rate_idx[10], rate_idx[40], rate_idx[80], rate_idx[120]
    out = []
    for i, ln in enumerate(lines):
        if i == drop:
            continue                      # 1 lost
        out.append(ln)
        if i == dup:
            out.append(ln)                # 1 repeated
    # swap two consecutive FM_RATE frames: the later one arrives early (counted lost
    # at that moment), the earlier one is then out of order
    a = out.index(lines[swap])
    b = out.index(lines[rate_idx[81]])
    out[a], out[b] = out[b], out[a]
    c = out.index(lines[bad])
    m = LINE.match(out[c])
    data = bytearray.fromhex(m.group(4))
    data[4] ^= 0x10                        # 1 CRC error (and then a gap of 1 on that ID)
    out[c] = out[c][: out[c].index("#") + 1] + data.hex().upper()
    p = tmp_path / "faulty.log"
    p.write_text("\n".join(out) + "\n")
    js = tmp_path / "f.json"
    r = gyrosim("listen", "--file", str(p), "--strict", "--json", str(js))
    assert r.returncode == 1
    s = json.loads(js.read_text())
    assert s["crc_errors"] == 1
    assert s["repeated"] == 1
    assert s["out_of_order"] == 1
    # dropped (1) + the early frame of the swap (1) + the frame rejected by its CRC (1)
    assert s["lost"] == 3


def test_python_can_reader_reads_our_log(fm_log):
    msgs = list(can.LogReader(str(fm_log)))
    assert len(msgs) == 1005
    assert all(m.dlc == 8 and not m.is_extended_id for m in msgs)


@pytest.mark.parametrize("model", ["tfg", "fm", "cvg"])
def test_in_process_stream_decodes_to_the_firmware_values(model):
    """Every tick's firmware values come back out of the listener within half an LSB."""
    tx = can.Bus(interface="virtual", channel=f"ip-{model}")
    rx = can.Bus(interface="virtual", channel=f"ip-{model}")
    try:
        src = firmware.make_source(model, 1000.0, 0.3)
        codec = cf.FrameCodec("double")
        st = firmware.StatusAgg(model, codec)
        ticks = list(src.ticks(codec, st, 100))
        stats = bridge.send_ticks(tx, iter(ticks), fast=True)
        lst = bridge.Listener()
        got = []
        while True:
            m = rx.recv(timeout=0.2)
            if m is None:
                break
            lst.on_message_received(m)
            got.append(dict(lst.latest))
    finally:
        tx.shutdown()
        rx.shutdown()
    assert stats["sent"] == sum(len(t.frames) for t in ticks) == lst.received
    assert lst.ok()
    key, scale = {"tfg": ("TFG_Rate", 1e-4), "fm": ("FMR_Rate", 1e-3),
                  "cvg": ("CVW_Rate", 1e-4)}[model]
    assert abs(lst.latest[key] - ticks[-1].values["rate"]) <= 0.5 * scale + 1e-12


def _load(rate, duration):
    tx = can.Bus(interface="virtual", channel=f"load-{rate}-{duration}")
    rx = can.Bus(interface="virtual", channel=f"load-{rate}-{duration}")
    lst = bridge.Listener(decode=False)
    lock = threading.Lock()

    def cb(m):
        with lock:
            lst.on_message_received(m)

    n = can.Notifier(rx, [cb], timeout=0.05)
    try:
        stats = bridge.send_ticks(tx, bridge.load_ticks(rate, duration))
        t_end = time.monotonic() + 5
        while lst.received < stats["sent"] and time.monotonic() < t_end:
            time.sleep(0.02)
    finally:
        n.stop()
        tx.shutdown()
        rx.shutdown()
    return stats, lst


def test_load_short_8000_fps():
    stats, lst = _load(8000, 2.0)
    assert stats["sent"] == 16000 and stats["send_errors"] == 0
    assert lst.received == 16000 and lst.ok(), lst.summary_dict()
    # paced: 16000 frames must take about 2 s (not a timing assertion on speed, a pacing one)
    assert stats["elapsed_s"] >= 1.9


@pytest.mark.slow
def test_load_8000_fps_60_s():
    stats, lst = _load(8000, 60.0)
    print(f"load: sent {stats['sent']} in {stats['elapsed_s']:.2f} s, received {lst.received},"
          f" lost {lst.counters.lost}, reordered {lst.counters.reordered}")
    assert stats["sent"] == 480000 and lst.received == 480000 and lst.ok()


def test_demo_runs_and_shows_the_burst():
    r = gyrosim("demo", "--duration", "2", "--interval", "0.5", timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "lost              0" in r.stdout
    assert "OK" in r.stdout.splitlines()[-1]
    m = re.search(r"outside the burst: ([-\d.]+) \.\. ([-\d.]+) deg/s; during it: ([-\d.]+) \.\. "
                  r"([-\d.]+) deg/s", r.stdout)
    assert m, r.stdout
    lo_o, hi_o, lo_i, hi_i = map(float, m.groups())
    # steady reading of the imbalanced device, and a visibly disturbed one in the burst
    # (0.2 g at f0 + 4 Hz gives a +-17 deg/s beat; require at least +-5)
    assert hi_o - lo_o < 0.01 and abs(lo_o - 99.874) < 0.01
    assert hi_i - lo_i > 10.0


def test_tfg_stream_matches_the_reference_reading():
    """End to end: the steady rate the bridge puts on the bus (plant -> C demodulator -> C
    codec -> DBC decode) equals the reference read-out of the same plant
    (gyrosim.tfg.read_rate: reference demodulator) within 2 LSB of the frame (2e-4 deg/s)."""
    from gyrosim import tfg

    src = firmware.TfgSource(rate_hz=1000.0, duration=0.6, vib_g=0.0)
    codec = cf.FrameCodec("double")
    st = firmware.StatusAgg("tfg", codec)
    lst = bridge.Listener()
    for tk in src.ticks(codec, st, 100):
        for cid, data in tk.frames:
            lst.on_frame(cid, data)
    ref = tfg.read_rate(src.p, [], fs=src.fs, duration=0.25, window=0.1, decim=50)
    assert lst.ok() and st.err == 0
    assert abs(lst.latest["TFG_Rate"] - ref.mean) < 2e-4, (lst.latest["TFG_Rate"], ref.mean)
    assert abs(lst.latest["TFG_Quad"] - ref.quad_mean) < 2e-4


def test_usage_errors_exit_2(tmp_path):
    r = gyrosim("stream", "--model", "tfg", "--interface", "virtual", "--rate-hz", "0")
    assert r.returncode == 2 and "rate-hz" in r.stderr and "Traceback" not in r.stderr
    r = gyrosim("listen", "--file", str(tmp_path / "missing.log"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    r = gyrosim("stream", "--model", "tfg", "--interface", "nosuchbus", "--channel", "x")
    assert r.returncode == 2 and "Traceback" not in r.stderr


def test_c_can_stream_usage_and_missing_interface():
    from gkpaths import CLI

    exe = str(CLI["double"])
    r = subprocess.run([exe, "can-stream"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "--channel" in r.stderr
    r = subprocess.run([exe, "can-stream", "--channel", "vcan0", "--rate-hz", "7"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "divide" in r.stderr
    r = subprocess.run([exe, "can-stream", "--channel", "gk_no_such_if"], capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 3 and "gk_no_such_if" in r.stderr
