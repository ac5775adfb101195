#!/usr/bin/env python3
"""trace_count.py ELF LOG [NM]: instructions executed between the first two executions of
trace_mark, from a `qemu-system-arm -singlestep -d exec,nochain -D LOG` run (each log line
"Trace N: host [cs_base/pc/flags/...] sym" is one executed instruction), per function."""
import collections
import subprocess
import sys


def main(argv):
    elf, log = argv[0], argv[1]
    nm = argv[2] if len(argv) > 2 else "arm-none-eabi-nm"
    syms = []
    for line in subprocess.run([nm, "-S", "--defined-only", elf], check=True,
                               stdout=subprocess.PIPE).stdout.decode().splitlines():
        p = line.split()
        if len(p) == 4 and p[2] in "tTwW":
            syms.append((int(p[0], 16) & ~1, int(p[1], 16), p[3]))

    def name(pc):
        for a, s, n in syms:
            if a <= pc < a + s:
                return n
        return "?"

    pcs = [int(l.split("[")[1].split("/")[1], 16) for l in open(log) if l.startswith("Trace")]
    marks = [i for i, pc in enumerate(pcs) if name(pc) == "trace_mark"]
    if len(marks) < 2:
        print("trace_count: trace_mark executed %d times" % len(marks))
        return 1
    seg = pcs[marks[0] + 1:marks[1]]
    per = collections.Counter(name(pc) for pc in seg)
    inside = sum(v for k, v in per.items() if k != "main")
    print("  single-step trace: %d instructions between the marks, %d inside the library call "
          "(%s)" % (len(seg), inside, ", ".join("%s %d" % kv for kv in per.most_common())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
