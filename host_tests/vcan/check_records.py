#!/usr/bin/env python3
"""Host-side checks of the records the guest wrote (see run_guest_test.sh).

[1] candump_bridge.log (candump -L on vcan0 while the python bridge streamed) decodes with
    the DBC, CRCs and counters are clean, and its frames are exactly the frames the bridge
    logged itself (bridge.log), in order; the python listener (`gyrosim listen` over
    socketcan, another process in the guest) received all of them cleanly.
[2] candump_c.log: frames of the C-only sender, clean; the C receiver saw all of them.
[3] candump_load.log: 8000 frames/s x LOAD_S s, nothing lost or reordered (candump record
    and C receiver).
[4] a slow C receiver (4 KiB receive buffer, 20 ms sleep per read) against 20000 frames:
    the kernel's drops are reported (SO_RXQ_OVFL), received + dropped = sent, exit 3.
[5] the python listener with a 4 KiB receive buffer against 20000 frames: its kernel drops
    (SO_MEMINFO on python-can's socket) are reported, received + dropped = sent.
"""

import re
import sys
from pathlib import Path

from gyrosim.can import bridge

OUT = Path(sys.argv[1])
LOAD_S = int(sys.argv[2])
fails = []
checks = []


def decode(name):
    lst = bridge.Listener()
    for ts, cid, data, ext in bridge.read_log(str(OUT / name)):
        lst.on_frame(cid, data, ext, ts)
    return lst


def frames(name):
    return [ln.split()[2] for ln in (OUT / name).read_text().splitlines() if ln.strip()]


def check(cond, msg):
    checks.append(cond)
    print(("ok   " if cond else "FAIL ") + msg)
    if not cond:
        fails.append(msg)


# [1]
lst = decode("candump_bridge.log")
print("-- [1] python bridge over socketcan, candump -L record decoded on the host")
lst.summary()
own = frames("bridge.log")
rec = frames("candump_bridge.log")
check(len(own) == 2 * 2000 + 20, f"bridge sent {len(own)} frames (2 s x 1 kHz x 2 + 20 status)")
check(rec == own, f"candump record ({len(rec)} frames) identical to the bridge's own log")
check(lst.ok(), "no lost / repeated / reordered / CRC / DLC errors")
lo, hi = lst.summary_dict()["ranges"].get("FMR_Rate", (None, None))
check(lo is not None and 48 < lo < 52 and 148 < hi < 152,
      f"decoded FM rate range {lo} .. {hi} deg/s (input 100 + 50 sin)")
import json  # noqa: E402

ls = json.loads((OUT / "listen.json").read_text()) if (OUT / "listen.json").exists() else None
check(ls is not None and ls["received"] == len(own) and ls["lost"] == 0 and ls["repeated"] == 0
      and ls["out_of_order"] == 0 and ls["crc_errors"] == 0,
      "python listener in the guest (socketcan, separate process): "
      + (f"{ls['received']} frames, lost {ls['lost']}, CRC errors {ls['crc_errors']}" if ls
         else "no summary"))
print("candump excerpt:")
for ln in (OUT / "candump_bridge.log").read_text().splitlines()[:6]:
    print("   ", ln)

# [1b]
rep = frames("candump_replay.log")
check(rep == own, f"canplayer read the bridge's candump -L log: replayed {len(rep)} frames, "
      "identical")

# [2]
print("-- [2] C-only gyrokit can-stream")
lst = decode("candump_c.log")
lst.summary()
check(lst.received == 2020 and lst.ok(), f"candump saw {lst.received} clean frames (2020 expected)")
rx = (OUT / "c_receive.txt").read_text()
check(re.search(r"received 2020 ok 2020 lost 0 repeated 0 wrongsequence 0 crc 0 .*"
                r"kernel-drops 0", rx) is not None,
      f"C receiver: {rx.strip()}")
last = lst.latest.get("TFG_Rate")
check(last is not None and abs(last - 100.0) < 0.01,
      f"C demodulated rate settles at 100 deg/s (last frame {last})")

# [3]
print("-- [3] load 8000 frames/s")
n = 8000 * LOAD_S
if (OUT / "candump_load.log").exists():
    lst = bridge.Listener(decode=False)
    for ts, cid, data, ext in bridge.read_log(str(OUT / "candump_load.log")):
        lst.on_frame(cid, data, ext, ts)
    s = lst.summary_dict()
    print(f"candump record: {s['received']} frames over {s['span_s']:.2f} s "
          f"({s['received'] / max(s['span_s'], 1e-9):.0f} frames/s), lost {s['lost']}, "
          f"out of order {s['out_of_order']}, CRC errors {s['crc_errors']}")
    check(s["received"] == n and lst.ok(), f"candump: {n} frames, nothing lost or reordered")
else:
    print("candump not run during the load phase (GK_LOAD_CANDUMP=0)")
print((OUT / "load_send.txt").read_text().strip())
rx = (OUT / "load_receive.txt").read_text().strip()
print(rx)
check(rx.startswith(f"received {n} ok {n} lost 0 repeated 0 wrongsequence 0 crc 0")
      and "kernel-drops 0" in rx, "C receiver: all frames in sequence, no kernel drops")
check(ls is not None and ls.get("kernel_drops") == 0,
      f"python listener [1]: kernel drops {ls.get('kernel_drops') if ls else None}")

print("-- [4] slow C receiver: kernel receive-queue drops")
n_slow = 20000
rx = (OUT / "slow_c_receive.txt").read_text().strip()
err = (OUT / "slow_c_receive.err").read_text().strip()
print(rx)
print(err)
m = re.search(r"received (\d+) .* kernel-drops (\d+)", rx)
rc = (OUT / "slow_c_rc.txt").read_text().strip()
check(m is not None and int(m.group(2)) > 0,
      f"C receiver reports kernel drops ({m.group(2) if m else '?'})")
check(m is not None and int(m.group(1)) + int(m.group(2)) == n_slow,
      f"received + dropped = sent ({m.group(1) if m else '?'} + {m.group(2) if m else '?'} "
      f"= {n_slow})")
check(rc == "3" and "kernel dropped" in err, f"the drops fail the receiver (exit {rc}) with a "
      "message")

print("-- [5] python listener: kernel receive-queue drops")
sl = (json.loads((OUT / "slow_listen.json").read_text())
      if (OUT / "slow_listen.json").exists() else None)
print((OUT / "slow_listen.txt").read_text().strip().splitlines()[-3:] if sl else "no summary")
check(sl is not None and (sl.get("kernel_drops") or 0) > 0,
      f"python listener reports kernel drops ({sl.get('kernel_drops') if sl else None})")
check(sl is not None and sl["received"] + (sl.get("kernel_drops") or 0) == n_slow,
      f"python: received + dropped = sent ({sl['received'] if sl else '?'} + "
      f"{sl.get('kernel_drops') if sl else '?'} = {n_slow})")

print(f"guest test: {len(fails)} failed" if fails else "guest test: all checks passed")
print(f"{len(checks) - len(fails)} passed, {len(fails)} failed")
sys.exit(1 if fails else 0)
