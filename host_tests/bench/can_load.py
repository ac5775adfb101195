"""CAN figures: C codec (through cffi) vs cantools per frame, side by side, and a 10 s
8000 frames/s load run on the python-can virtual bus (nothing may be lost or reordered)."""

import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))

import can  # noqa: E402

from gyrosim.can import c as cf  # noqa: E402
from gyrosim.can import bridge, e2e, load_dbc  # noqa: E402

N = 20000
db = load_dbc()
msg = db.get_message_by_name("GK_TFG_RATE")
codec = cf.FrameCodec("double")

t0 = time.perf_counter()
for i in range(N):
    codec.pack("tfg_rate", i * 0.01, -2.5)
t_c = (time.perf_counter() - t0) / N
vals = {"TFG_Crc": 0, "TFG_Counter": 0, "TFG_RateSat": 0, "TFG_QuadSat": 0, "TFG_Warn": 0,
        "TFG_Err": 0, "TFG_Rate": 0.0, "TFG_Quad": -2.5}
t0 = time.perf_counter()
for i in range(N):
    vals["TFG_Rate"] = i * 0.01
    vals["TFG_Counter"] = i & 15
    e2e.seal(0x110, msg.encode(vals))
t_py = (time.perf_counter() - t0) / N
st, fr = codec.pack("tfg_rate", 100.0, -2.5)
t0 = time.perf_counter()
for i in range(N):
    codec.unpack(fr.id, fr.data, check_counter=False)
t_cu = (time.perf_counter() - t0) / N
t0 = time.perf_counter()
for i in range(N):
    e2e.frame_crc(fr.id, fr.data)
    msg.decode(fr.data, decode_choices=False)
t_pu = (time.perf_counter() - t0) / N
print(f"pack   : C codec via cffi {1e6 * t_c:.2f} us/frame, cantools encode + Python CRC "
      f"{1e6 * t_py:.2f} us/frame (ratio {t_py / t_c:.1f})")
print(f"unpack : C codec via cffi {1e6 * t_cu:.2f} us/frame, Python CRC + cantools decode "
      f"{1e6 * t_pu:.2f} us/frame (ratio {t_pu / t_cu:.1f})")

tx = can.Bus(interface="virtual", channel="bench-load")
rx = can.Bus(interface="virtual", channel="bench-load")
lst = bridge.Listener(decode=False)
lock = threading.Lock()


def cb(m):
    with lock:
        lst.on_message_received(m)


n = can.Notifier(rx, [cb], timeout=0.05)
stats = bridge.send_ticks(tx, bridge.load_ticks(8000, 10.0))
t_end = time.monotonic() + 5
while lst.received < stats["sent"] and time.monotonic() < t_end:
    time.sleep(0.02)
n.stop()
tx.shutdown()
rx.shutdown()
c = lst.counters
print(f"virtual-bus load: sent {stats['sent']} frames in {stats['elapsed_s']:.2f} s "
      f"({stats['sent'] / stats['elapsed_s']:.0f} frames/s), received {lst.received}, lost "
      f"{c.lost}, repeated {c.repeated}, out of order {c.reordered}, CRC errors {lst.crc_errors}")
sys.exit(0 if lst.ok() and lst.received == stats["sent"] else 1)
