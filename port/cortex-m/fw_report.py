#!/usr/bin/env python3
"""Firmware reports for the Cortex-M builds of libgyrokit (standard library only).

  fw_report.py check --target NAME:DIR ...   mechanical library rules (exit 1 on violation)
  fw_report.py size  --target NAME:DIR ...   text/data/bss per module, linked flash, sizeof
  fw_report.py stack --target NAME:DIR ...   frame per function, worst case per public call
  fw_report.py budgets --target NAME:DIR --bench NAME:FILE ...
                                             target-bench figures and library flash against
                                             budgets.txt (exit 1 when one is exceeded)

DIR is build/cortex-m4f or build/cortex-m7: lib/*.o with GCC's -fstack-usage (.su) and -fcallgraph-info=su (.ci)
files next to them, probe.elf/probe.map (every library function kept, libm/libgcc linked in).

Stack model. The frame of a library function is GCC's own figure (.ci label = .su value: the
bytes the function's prologue reserves, including saved registers). Functions outside the
library (libm, libgcc, libc) come without .su files, so their frames and calls are recovered
from the disassembly of probe.elf: every push/stmdb/vpush/`str ..., [sp, #-n]!`/sub sp in the
function body is summed (an upper bound when several paths push differently), every bl/blx
to a symbol and every b/b.w to another function's entry (a tail call, counted conservatively as
a nested call) is an edge; `blx rN`/`bx rN` other than returns is an indirect call and is
reported. The same disassembly is run on the library functions to cross-check it against GCC.
Worst-case depth of f = frame(f) + max over callees g of depth(g); a cycle (recursion) makes it
unbounded and is an error inside lib/.
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile

def read_forbidden(path):
    """The forbidden-symbol list (host_tests/forbidden_symbols.txt, shared with symcheck.sh)."""
    out = set()
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                out.add(line)
    if not out:
        raise SystemExit("fw_report: %s lists no symbols" % path)
    return out


def read_budgets(path):
    """budgets.txt: `insns BOARD MAX NAME...` and `flash BOARD MAX_BYTES libgyrokit` lines."""
    insns, flash = [], {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            p = line.split(None, 3)
            if len(p) != 4 or p[0] not in ("insns", "flash"):
                raise SystemExit("fw_report: %s:%d: want 'insns|flash BOARD MAX NAME'" % (path, n))
            kind, board, limit, name = p[0], p[1], int(p[2]), p[3].strip()
            if kind == "insns":
                insns.append((board, name, limit))
            else:
                flash[board] = limit
    return insns, flash


def sh(cmd):
    return subprocess.run(cmd, check=True, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE).stdout.decode("utf-8", "replace")


def targets(args):
    out = []
    for spec in args.target:
        name, d = spec.split(":", 1)
        objs = sorted(glob.glob(os.path.join(d, "lib", "*.o")))
        out.append((name, d, objs))
    return out


# ---------------------------------------------------------------- call graph from .ci files
CI_NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"(.*?)\}')
CI_EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
CI_BYTES = re.compile(r"\\n(\d+) bytes \(([^)]*)\)")


def read_ci(objs):
    """Returns (frames{title: (bytes, qualifier, label_location)}, edges{title: set}, externals)."""
    frames, edges, ext = {}, {}, set()
    for o in objs:
        ci = o[:-2] + ".ci"
        if not os.path.exists(ci):
            raise SystemExit("fw_report: %s missing (compile with -fcallgraph-info=su)" % ci)
        text = open(ci).read()
        for m in CI_NODE.finditer(text):
            title, label, rest = m.group(1), m.group(2), m.group(3)
            b = CI_BYTES.search(label)
            if b:
                loc = label.split("\\n")[1] if "\\n" in label else ""
                frames[title] = (int(b.group(1)), b.group(2), loc)
            elif "ellipse" in rest:
                ext.add(title)
        for m in CI_EDGE.finditer(text):
            edges.setdefault(m.group(1), set()).add(m.group(2))
    ext -= set(frames)
    # The .su files (GCC's -fstack-usage output) must say the same as the .ci labels.
    su_count = 0
    for o in objs:
        su = o[:-2] + ".su"
        if not os.path.exists(su):
            raise SystemExit("fw_report: %s missing (compile with -fstack-usage)" % su)
        for line in open(su):
            p = line.rstrip("\n").split("\t")
            if len(p) < 3:
                continue
            loc, fn = p[0].rsplit(":", 1)
            hits = [t for t, v in frames.items()
                    if v[2] == loc and t.split(":")[-1].split(".")[0] == fn.split(".")[0]]
            if not hits or any(frames[t][0] != int(p[1]) for t in hits):
                raise SystemExit("fw_report: %s: %s %s bytes disagrees with the call graph"
                                 % (su, p[0], p[1]))
            su_count += 1
    read_ci.su_count = su_count
    return frames, edges, ext


# ---------------------------------------------------------------- disassembly of probe.elf
FUNC_HDR = re.compile(r"^([0-9a-f]+) <([^>]+)>:\s*$")
INSN = re.compile(r"^\s*([0-9a-f]+):\s+(?:[0-9a-f]{4}(?: [0-9a-f]{4})?\s+)?([a-z][\w.]*)\s*(.*)$")
REGLIST = re.compile(r"\{([^}]*)\}")


def count_regs(lst):
    n = 0
    for part in lst.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-")
            n += int(b.strip()[1:]) - int(a.strip()[1:]) + 1
        else:
            n += 1
    return n


def disasm(prefix, elf):
    """Returns {func: {"frame": bytes, "calls": set, "indirect": bool, "dynamic": bool}}."""
    text = sh([prefix + "objdump", "-d", "--no-show-raw-insn", elf])
    funcs, cur = {}, None
    for line in text.splitlines():
        h = FUNC_HDR.match(line)
        if h:
            cur = h.group(2)
            funcs.setdefault(cur, {"frame": 0, "calls": set(), "indirect": False,
                                   "dynamic": False})
            continue
        if cur is None:
            continue
        m = INSN.match(line)
        if not m:
            continue
        mn, ops = m.group(2), m.group(3)
        f = funcs[cur]
        base = mn.split(".")[0]
        if base in ("push", "vpush") or (base in ("stmdb", "stmfd") and ops.startswith("sp!")):
            r = REGLIST.search(ops)
            if r:
                regs = count_regs(r.group(1))
                wide = 8 if "d" in r.group(1).split(",")[0].strip()[:1] else 4
                f["frame"] += regs * wide
        elif base in ("sub", "subw") and re.match(r"sp,\s*(sp,\s*)?#", ops):
            f["frame"] += int(re.search(r"#(\d+)", ops).group(1))
        elif base in ("sub", "subw") and re.match(r"sp,\s*(sp,\s*)?r", ops):
            f["dynamic"] = True
        elif base.startswith("str") and re.search(r"\[sp, #-(\d+)\]!", ops):
            f["frame"] += int(re.search(r"\[sp, #-(\d+)\]!", ops).group(1))
        elif base in ("bl", "blx"):
            t = re.search(r"<([^>+]+)>", ops)
            if t:
                f["calls"].add(t.group(1))
            elif base == "blx":
                f["indirect"] = True
        elif base in ("b", "bx") or re.match(r"b(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)$",
                                             base):
            t = re.search(r"<([^>]+)>", ops)
            if t and "+" not in t.group(1) and t.group(1) != cur:
                f["calls"].add(t.group(1))  # tail call to another function's entry
            elif base == "bx" and not ops.startswith("lr"):
                f["indirect"] = True
    return funcs


# ---------------------------------------------------------------- graph evaluation
def find_cycles(nodes, succ):
    """Tarjan's SCC without recursion: returns the list of cycles (SCCs with a loop)."""
    index, low, onstack, stack, sccs = {}, {}, set(), [], []
    counter = [0]
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(sorted(succ.get(root, ()))))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        onstack.add(root)
        while work:
            v, it = work[-1]
            advanced = False
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    onstack.add(w)
                    work.append((w, iter(sorted(succ.get(w, ())))))
                    advanced = True
                    break
                if w in onstack:
                    low[v] = min(low[v], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    onstack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1 or v in succ.get(v, ()):
                    sccs.append(sorted(comp))
    return sccs


def worst_depth(start, frame, succ, cyclic):
    """Longest weighted path from start (iterative DFS with memo); None if a cycle is reachable."""
    memo = {}
    stack = [(start, False)]
    while stack:
        v, done = stack.pop()
        if v in memo:
            continue
        if v in cyclic:
            memo[v] = (None, [v])
            continue
        kids = sorted(succ.get(v, ()))
        if not done:
            stack.append((v, True))
            stack.extend((k, False) for k in kids if k not in memo)
            continue
        best, path = 0, []
        for k in kids:
            d, p = memo.get(k, (0, [k]))
            if d is None:
                best, path = None, p
                break
            if d > best:
                best, path = d, p
        memo[v] = (None, [v] + path) if best is None else (frame.get(v, 0) + best, [v] + path)
    return memo[start]


def build_graph(prefix, d, objs):
    frames, edges, ext = read_ci(objs)
    dis = disasm(prefix, os.path.join(d, "probe.elf"))
    # map .ci titles "lib/x.c:static_fn" to the bare symbol for the disassembly cross-check
    bare = {t: t.split(":")[-1] for t in frames}
    frame = {t: v[0] for t, v in frames.items()}
    succ = {t: set(s) for t, s in edges.items()}
    notes = {"indirect": set(), "dynamic": set(), "unknown": set()}
    for t, v in frames.items():
        if "dynamic" in v[1]:
            notes["dynamic"].add(t)
    for t, s in edges.items():
        if "__indirect_call" in s:
            notes["indirect"].add(t)
    # external closure from the disassembly
    todo = sorted(ext)
    seen = set(frames)
    while todo:
        e = todo.pop()
        if e in seen:
            continue
        seen.add(e)
        if e == "__indirect_call":
            frame[e] = 0
            continue
        info = dis.get(e)
        if info is None:
            notes["unknown"].add(e)
            frame[e] = 0
            continue
        frame[e] = info["frame"]
        succ[e] = set(info["calls"])
        if info["indirect"]:
            notes["indirect"].add(e)
        if info["dynamic"]:
            notes["dynamic"].add(e)
        todo.extend(info["calls"])
    # cross-check: disassembly frame vs GCC frame for library functions present in probe.elf
    mism = []
    for t, v in frames.items():
        info = dis.get(bare[t])
        if info is not None and info["frame"] != v[0]:
            mism.append((t, v[0], info["frame"]))
    return frames, frame, succ, ext, notes, mism


def public_functions(prefix, objs):
    out = []
    for line in sh([prefix + "nm", "-g", "--defined-only"] + objs).splitlines():
        p = line.split()
        if len(p) == 3 and p[1] == "T":
            out.append(p[2])
    return sorted(set(out))


# ---------------------------------------------------------------- commands
def cmd_check(args):
    bad = False
    for name, d, objs in targets(args):
        if not objs:
            print("check %s: no library objects in %s" % (name, d))
            return 1
        problems = []
        for o in objs:
            und = {l.split()[-1] for l in sh([args.prefix + "nm", "-u", o]).splitlines() if l.strip()}
            hit = sorted(und & read_forbidden(args.forbidden))
            if hit:
                problems.append("%s references %s" % (os.path.basename(o), ", ".join(hit)))
            soft_d = sorted(s for s in und if re.match(r"__aeabi_(d|l2d|ul2d|i2d|ui2d|f2d)", s))
            if name == "m4f" and soft_d:
                print("  note %s: %s calls software double-precision helpers %s" %
                      (name, os.path.basename(o), ", ".join(soft_d)))
        sz = sh([args.prefix + "size", "-A"] + objs)
        cur = None
        for line in sz.splitlines():
            if line.endswith(":") or " :" in line:
                cur = os.path.basename(line.split(" ")[0].rstrip(":"))
                continue
            p = line.split()
            if len(p) >= 2 and p[1].isdigit() and int(p[1]) > 0 and (
                    p[0].startswith(".data") or p[0].startswith(".bss") or p[0] == "COMMON"):
                problems.append("%s has mutable global state: %s %s bytes" % (cur, p[0], p[1]))
        frames, frame, succ, ext, notes, mism = build_graph(args.prefix, d, objs)
        lib_nodes = set(frames)
        lib_succ = {k: {x for x in v if x in lib_nodes} for k, v in succ.items() if k in lib_nodes}
        for c in find_cycles(sorted(lib_nodes), lib_succ):
            problems.append("recursion in lib/: " + " -> ".join(c))
        for t in sorted(notes["dynamic"] & lib_nodes):
            problems.append("dynamic stack (VLA/alloca) in %s" % t)
        status = "clean" if not problems else "VIOLATIONS"
        print("check %s: %d objects, %d functions: %s (forbidden symbols, .data/.bss, "
              "dynamic frames, recursion)" % (name, len(objs), len(lib_nodes), status))
        for p in problems:
            print("  ERROR " + p)
        for t in sorted(notes["indirect"] & lib_nodes):
            print("  note: indirect call in %s (stack bound does not cover the callee)" % t)
        bad = bad or bool(problems)
    return 1 if bad else 0


def parse_map(path):
    """Sizes of allocated input sections in probe.map, grouped by origin."""
    groups = {}
    sect_re = re.compile(r"^\s*(\.[\w.]+)?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)$")
    out_sec = None
    pending = None
    for line in open(path):
        line = line.rstrip("\n")
        if re.match(r"^\.(text|data|bss|init_array|ARM\.exidx|ARM\.extab)\b", line):
            out_sec = line.split()[0]
        elif re.match(r"^\.\S+", line) or line.startswith("/DISCARD/"):
            out_sec = None
        if out_sec is None:
            continue
        if re.match(r"^ \.[\w.]+$", line):
            pending = line.strip()
            continue
        m = sect_re.match(line if pending is None else " " + pending + line)
        pending = None
        if not m or m.group(1) is None:
            continue
        size = int(m.group(3), 16)
        origin = m.group(4)
        if "libgyrokit.a" in origin:
            g = "libgyrokit"
        elif "libm.a" in origin:
            g = "libm"
        elif "libgcc.a" in origin:
            g = "libgcc"
        elif "libc.a" in origin or "libg.a" in origin or "rdimon" in origin:
            g = "libc"
        else:
            g = "startup/probe"
        key = "flash" if out_sec in (".text", ".ARM.exidx", ".ARM.extab", ".init_array") else (
            "data" if out_sec == ".data" else "bss")
        groups.setdefault(g, {"flash": 0, "data": 0, "bss": 0})[key] += size
        if g in ("libm", "libgcc", "libc") and key == "flash":
            member = origin.rsplit("(", 1)[-1].rstrip(")")
            members = groups.setdefault("_members", {})
            members[(g, member)] = members.get((g, member), 0) + size
    return groups


STRUCT_RE = re.compile(r"\b(typedef\s+)?struct\s+(\w+)?\s*\{")
INIT_RE = re.compile(r"\b\w+\s+(gk_\w+_init\w*)\s*\(\s*(?:struct\s+)?(\w+)\s*\*")


def public_structs(incdir):
    """(type expressions, instance type names) defined in the public headers."""
    types, inst = [], set()
    for h in sorted(glob.glob(os.path.join(incdir, "gyrokit", "*.h"))):
        text = open(h).read()
        text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
        text = re.sub(r"//[^\n]*", "", text)
        for m in STRUCT_RE.finditer(text):
            depth, i = 0, m.end() - 1
            while i < len(text):
                if text[i] == "{":
                    depth += 1
                elif text[i] == "}":
                    depth -= 1
                    if depth == 0:
                        break
                i += 1
            tail = re.match(r"\s*(\w+)\s*;", text[i + 1:])
            if m.group(1) and tail:
                types.append((tail.group(1), tail.group(1), os.path.basename(h)))
            elif m.group(2):
                types.append(("struct " + m.group(2), m.group(2), os.path.basename(h)))
        for m in INIT_RE.finditer(text):
            inst.add(m.group(2))
    # a type declared twice (typedef + tag) appears once
    uniq, seen = [], set()
    for t in types:
        if t[1] not in seen:
            seen.add(t[1])
            uniq.append(t)
    return uniq, inst


def sizeofs(prefix, cpu, types):
    """sizeof of each type, measured by the cross compiler: one object per header holding a
    char array of sizeof(T) per type; nm -S prints the array sizes. Nothing is run."""
    res = {}
    by_header = {}
    for i, (expr, _n, h) in enumerate(types):
        by_header.setdefault(h, []).append(i)
    with tempfile.TemporaryDirectory() as tmp:
        for h, idx in sorted(by_header.items()):
            src = ['#include "gyrokit/%s"' % h]
            for i in idx:
                src.append("const unsigned char gk_sizeof_%d[sizeof(%s)] = {0};" % (i, types[i][0]))
            c = os.path.join(tmp, "sz.c")
            o = os.path.join(tmp, "sz.o")
            open(c, "w").write("\n".join(src) + "\n")
            p = subprocess.run([prefix + "gcc"] + cpu.split() +
                               ["-std=c99", "-Iinclude", "-c", c, "-o", o],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            if p.returncode != 0:
                print("  note: include/gyrokit/%s does not compile on its own; its structs "
                      "are not measured" % h)
                continue
            for line in sh([prefix + "nm", "-S", o]).splitlines():
                q = line.split()
                if len(q) == 4 and q[3].startswith("gk_sizeof_"):
                    res[types[int(q[3][10:])][1]] = int(q[1], 16)
    return res


def cmd_size(args):
    bad = False
    rows = {}
    for name, d, objs in targets(args):
        print("== size %s (-Os): per module (bytes; flash = text + data)" % name)
        out = sh([args.prefix + "size"] + objs)
        tot = [0, 0, 0]
        print("  %-22s %8s %6s %6s %8s" % ("module", "text", "data", "bss", "flash"))
        for line in out.splitlines()[1:]:
            p = line.split()
            t, da, b = int(p[0]), int(p[1]), int(p[2])
            tot = [tot[0] + t, tot[1] + da, tot[2] + b]
            print("  %-22s %8d %6d %6d %8d" % (os.path.basename(p[5]), t, da, b, t + da))
        print("  %-22s %8d %6d %6d %8d" % ("TOTAL libgyrokit", tot[0], tot[1], tot[2],
                                           tot[0] + tot[1]))
        groups = parse_map(os.path.join(d, "probe.map"))
        print("  linked, every public function kept (--gc-sections), by origin:")
        for g in ("libgyrokit", "libm", "libgcc", "libc", "startup/probe"):  # not "_members"
            if g in groups:
                v = groups[g]
                print("    %-14s flash %7d  data %5d  bss %5d" % (g, v["flash"], v["data"], v["bss"]))
        top = sorted(groups.get("_members", {}).items(), key=lambda kv: -kv[1])[:10]
        if top:
            print("    largest pulled-in members: " + ", ".join(
                "%s %d" % (m.replace("lib_a-", "").replace(".o", ""), v) for (g, m), v in top))
        lib_flash = tot[0] + tot[1]
        deps = sum(groups.get(g, {}).get("flash", 0) for g in ("libgyrokit", "libm", "libgcc"))
        rows[name] = (lib_flash, deps)
        limit = read_budgets(args.budgets)[1].get(name)
        if limit is not None:
            verdict = "PASS" if lib_flash <= limit else "FAIL"
            print("  flash budget (%s, %s): libgyrokit %d B <= %d B: %s; with the libm/libgcc "
                  "code it pulls in: %d B%s" % (name, os.path.basename(args.budgets), lib_flash,
                                               limit, verdict, deps,
                                               "" if deps <= limit else " (over)"))
            bad = bad or verdict == "FAIL"
            if name == "m4f":
                print("  flash contract (whole library <= 32768 B on the M4F float build): %d B: %s"
                      % (lib_flash, "met" if lib_flash <= 32768 else
                         "NOT MET by %d B (the gate above only stops growth)" % (lib_flash - 32768)))
    types, inst = public_structs("include")
    cpus = {"m4f": args.cpu_m4f, "m7": args.cpu_m7}
    res = {n: sizeofs(args.prefix, cpus[n], types) for n in cpus if cpus[n]}
    print("== sizeof of the public structs (bytes; instance = first argument of a *_init)")
    print("  %-28s %-12s %6s %6s  %s" % ("type", "header", "m4f", "m7", "check"))
    for expr, n, h in types:
        a = res.get("m4f", {}).get(n)
        b = res.get("m7", {}).get(n)
        if n in inst:
            # The budget is the M4F float build's (the MCU class it is meant for); the M7
            # double build is reported against the same figure for information.
            ok4 = a is None or a <= args.struct_limit
            ok7 = b is None or b <= args.struct_limit
            chk = "instance <= %d: m4f %s, m7 %s" % (args.struct_limit, "PASS" if ok4 else "FAIL",
                                                     "ok" if ok7 else "over (double build)")
            bad = bad or not ok4
        else:
            chk = "-"
        print("  %-28s %-12s %6s %6s  %s" % (n, h, a, b, chk))
    return 1 if bad else 0


def cmd_stack(args):
    bad = False
    over_ungated = False
    gated = set(args.gate_boards.split(",")) if args.gate_boards else None
    if gated is None:
        gated = {name for name, _d, _o in targets(args)}
    for name, d, objs in targets(args):
        frames, frame, succ, ext, notes, mism = build_graph(args.prefix, d, objs)
        print("== stack %s: GCC -fstack-usage, bytes per function (static frame; %d .su "
              "entries, all equal to the -fcallgraph-info labels)" % (name, read_ci.su_count))
        for t in sorted(frames, key=lambda x: (frames[x][2], x)):
            print("  %-44s %5d  %-8s %s" % (t.split(":")[-1], frames[t][0], frames[t][1],
                                           frames[t][2]))
        cyc = set()
        for c in find_cycles(sorted(frame), succ):
            cyc.update(c)
            where = "lib/" if any(x in frames for x in c) else "external code"
            print("  RECURSION (%s): %s" % (where, " -> ".join(c)))
            if where == "lib/":
                bad = True
        if mism:
            print("  disassembly cross-check: %d frame(s) differ from GCC's: %s" % (
                len(mism), ", ".join("%s gcc=%d dis=%d" % m for m in mism[:8])))
        else:
            print("  disassembly cross-check: frame of every library function in probe.elf "
                  "equals GCC's .su figure")
        ext_used = sorted(e for e in frame if e not in frames)
        if ext_used:
            print("  external callees (frame from disassembly): " + ", ".join(
                "%s %d" % (e, frame[e]) for e in ext_used))
        if notes["unknown"]:
            print("  WARNING: no code found for %s (counted as 0)" % ", ".join(sorted(notes["unknown"])))
        # Callees that are unreachable for the argument ranges the library passes (see
        # tools/docs/firmware.md): their edges are cut for the second figure only.
        # Context-sensitive: only calls made from the reviewed files (--bounded-files) go to
        # "~r" copies of the trigonometric functions whose argument reduction cannot reach them.
        cut = set(args.unreachable.split(",")) if args.unreachable else set()
        bfiles = set(args.bounded_files.split(",")) if args.bounded_files else set()
        trig = {"sinf", "cosf", "tanf", "sincosf", "sin", "cos", "tan", "sincos",
                "__ieee754_rem_pio2f", "__ieee754_rem_pio2"}
        succ_cut = {k: set(v) for k, v in succ.items()}
        for t in list(frame):
            if t in trig:
                frame[t + "~r"] = frame[t]
                succ_cut[t + "~r"] = {(x + "~r" if x in trig else x) for x in succ.get(t, ())
                                      if x not in cut}
        for t, v in frames.items():
            if v[2].split(":")[0] in bfiles:
                succ_cut[t] = {(x + "~r" if x in trig else x) for x in succ.get(t, ())}
        print("== stack %s: worst-case depth of each public function (bytes, limit %d)"
              % (name, args.stack_limit))
        print("  %-34s %6s %6s  %-5s %s" % ("function", "all", "ranged", "", "deepest path (all paths)"))
        for f in public_functions(args.prefix, objs):
            dep, path = worst_depth(f, frame, succ, cyc)
            dep2, _path2 = worst_depth(f, frame, succ_cut, cyc)
            flags = []
            if any(p in notes["indirect"] for p in path):
                flags.append("indirect call")
            if dep is None or dep2 is None:
                verdict = "FAIL (unbounded: recursion)"
                bad = True
            elif dep2 > args.stack_limit and name not in gated:
                verdict = "OVER"  # reported, not gated: the budget is the gated boards'
                over_ungated = True
            elif dep2 > args.stack_limit:
                verdict = "FAIL"
                bad = True
            elif dep > args.stack_limit:
                verdict = "ok*"
            else:
                verdict = "ok"
            print("  %-34s %6s %6s  %-5s %s%s" % (f, "inf" if dep is None else dep,
                                                  "inf" if dep2 is None else dep2, verdict,
                                                  " > ".join(p.split(":")[-1] for p in path),
                                                  (" [" + ", ".join(flags) + "]") if flags else ""))
            if dep2 is not None and dep2 != dep:
                print("  %-34s %6s %6s  %-5s ranged: %s" % ("", "", "", "",
                                                           " > ".join(p.split(":")[-1].replace("~r", "")
                                                                      for p in _path2)))
        if cut:
            print("  all = every path of the call graph; ranged = calls of sin/cos/tan made from\n"
                  "  %s cannot enter %s (newlib's huge-argument\n"
                  "  reduction, entered only for |x| >= 2^7*pi/2 (float) / 2^20*pi/2 (double); the\n"
                  "  arguments there are bounded by |x| <= pi, see firmware.md). ok* = within the\n"
                  "  limit only with that argument range; other call sites keep every path."
                  % (", ".join(sorted(bfiles)) or "(none)", ", ".join(sorted(cut))))
    if over_ungated:
        print("  OVER = above the limit on a board the budget does not gate (the stack budget is\n"
              "  the %s build's); stated in the docs as a known excess, not a pass."
              % ", ".join(sorted(gated)))
    return 1 if bad else 0


BENCH_LINE = re.compile(r"^  (?P<name>\S.*?)\s+gross\s+(?P<gross>[-\d.]+)\s+net\s+(?P<net>[-\d.]+)")


def lib_flash(prefix, objs):
    tot = 0
    for line in sh([prefix + "size"] + objs).splitlines()[1:]:
        p = line.split()
        tot += int(p[0]) + int(p[1])
    return tot


def cmd_budgets(args):
    """Checks target-bench's output against budgets.txt: every budgeted hot path measured
    and within its budget (net instructions per call), every budgeted library within its flash."""
    insns, flash = read_budgets(args.budgets)
    measured = {}
    for spec in args.bench:
        board, path = spec.split(":", 1)
        with open(path) as f:
            for line in f:
                m = BENCH_LINE.match(line.rstrip("\n"))
                if m:
                    measured[(board, m.group("name").strip())] = float(m.group("net"))
    bad = []
    print("== budgets (%s): net instructions per call under qemu -icount shift=0" % args.budgets)
    print("  %-4s %-52s %10s %8s %8s  %s" % ("board", "hot path", "measured", "budget",
                                                "headroom", "check"))
    for board, name, limit in insns:
        got = measured.get((board, name))
        if got is None:
            print("  %-4s %-52s %10s %8d %8s  %s" % (board, name, "-", limit, "-", "NOT MEASURED"))
            bad.append("%s %s: not measured (renamed or removed? update budgets.txt)" % (board, name))
            continue
        ok = got <= limit
        print("  %-4s %-52s %10.1f %8d %7.1f%%  %s" % (board, name, got, limit,
                                                      100.0 * (limit - got) / limit,
                                                      "ok" if ok else "OVER BUDGET"))
        if not ok:
            bad.append("%s %s: %.1f instructions > budget %d" % (board, name, got, limit))
    budgeted = {(b, n) for b, n, _ in insns}
    for key in sorted(set(measured) - budgeted):
        print("  note: %s %s has no budget (%.1f instructions)" % (key[0], key[1], measured[key]))
    for name, d, objs in targets(args):
        if name not in flash:
            continue
        got = lib_flash(args.prefix, objs)
        ok = got <= flash[name]
        print("  %-4s %-52s %10d %8d %7.1f%%  %s" % (name, "flash: libgyrokit (text + data, -Os)", got,
                                                      flash[name], 100.0 * (flash[name] - got) / flash[name],
                                                      "ok" if ok else "OVER BUDGET"))
        if not ok:
            bad.append("%s libgyrokit flash %d B > budget %d B" % (name, got, flash[name]))
    for b in bad:
        print("  FAILED: " + b)
    print("budgets: %d hot-path and %d flash budgets, %s" % (
        len(insns), len(flash), "all met" if not bad else "%d FAILED" % len(bad)))
    return 1 if bad else 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=["check", "size", "stack", "budgets"])
    ap.add_argument("--prefix", default="arm-none-eabi-")
    ap.add_argument("--target", action="append", required=True)
    ap.add_argument("--forbidden", default="host_tests/forbidden_symbols.txt",
                    help="forbidden-symbol list, one name a line")
    ap.add_argument("--budgets", default="port/cortex-m/budgets.txt",
                    help="instruction and flash budgets")
    ap.add_argument("--bench", action="append", default=[],
                    help="BOARD:FILE, target-bench output of a board (budgets command)")
    ap.add_argument("--struct-limit", type=int, default=256)
    ap.add_argument("--stack-limit", type=int, default=512)
    ap.add_argument("--gate-boards", default="",
                    help="boards whose stack is gated by the limit (default: every board)")
    ap.add_argument("--unreachable", default="",
                    help="comma-separated callees cut for the 'ranged' stack figure")
    ap.add_argument("--bounded-files", default="",
                    help="comma-separated lib/ files whose sin/cos/tan arguments are |x| <= pi")
    ap.add_argument("--cpu-m4f", default="")
    ap.add_argument("--cpu-m7", default="")
    args = ap.parse_args(argv)
    return {"check": cmd_check, "size": cmd_size, "stack": cmd_stack,
            "budgets": cmd_budgets}[args.command](args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
