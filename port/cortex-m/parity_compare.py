#!/usr/bin/env python3
"""parity_compare.py HOST.txt TARGET.txt LABEL: per result name, how many of the bit patterns
printed by parity_main.c differ between the host and the target build, and the largest
difference in units in the last place (ulp) and relative terms. Status lines must be equal.
Exit 1 if a status differs or a result is missing on one side."""
import struct
import sys
from collections import OrderedDict


def load(path):
    vals = OrderedDict()
    for line in open(path):
        p = line.split()
        if len(p) == 3:
            vals[(p[0], p[1])] = p[2]
    return vals


def ordered(bits, width):
    """Bit pattern -> integer monotonic in the real value (for ulp distances)."""
    v = int(bits, 16)
    sign = 1 << (width - 1)
    return (sign - 1 - (v - sign)) * -1 if v & sign else v


def to_real(bits, width):
    b = int(bits, 16).to_bytes(width // 8, "big")
    return struct.unpack(">f" if width == 32 else ">d", b)[0]


def main(argv):
    host, tgt, label = load(argv[0]), load(argv[1]), argv[2]
    bad = False
    stats = OrderedDict()
    for key in list(host) + [k for k in tgt if k not in host]:
        name = key[0]
        s = stats.setdefault(name, {"n": 0, "diff": 0, "ulp": 0, "rel": 0.0, "missing": 0})
        s["n"] += 1
        if key not in host or key not in tgt:
            s["missing"] += 1
            bad = True
            continue
        a, b = host[key], tgt[key]
        if a == b:
            continue
        s["diff"] += 1
        if name.endswith(".status"):
            bad = True
            continue
        width = 4 * len(a)
        s["ulp"] = max(s["ulp"], abs(ordered(a, width) - ordered(b, width)))
        x, y = to_real(a, width), to_real(b, width)
        if x != 0:
            s["rel"] = max(s["rel"], abs(x - y) / abs(x))
    print("== float parity %s: host vs target, bit patterns of the same calls" % label)
    print("  %-32s %6s %8s %8s %10s" % ("result", "count", "differ", "max ulp", "max rel"))
    for name, s in stats.items():
        print("  %-32s %6d %8d %8d %10.2e%s" % (name, s["n"], s["diff"], s["ulp"], s["rel"],
                                                 "  MISSING %d" % s["missing"] if s["missing"] else
                                                 ("  STATUS DIFFERS" if name.endswith(".status")
                                                  and s["diff"] else "")))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
