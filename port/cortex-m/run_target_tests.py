#!/usr/bin/env python3
"""Run the Unity test images under qemu-system-arm and check them.

For every target (name:machine:elf_dir:host_test_dir:label) and every test name:
  * run `timeout T qemu-system-arm -M machine -icount shift=0 ... -kernel elf_dir/<test>.elf`
    with the instruction budgets of its test cases (--budgets, test_budgets.txt) on the
    semihosting command line: the guest's watchdog (watchdog.c) stops a test case that runs
    past its budget with status 123 and a line naming it. Under -icount the guest's time is
    its instruction count, so host load cannot make a test fail; T (wall clock) is only a
    backstop, many times the longest run, for a guest that cannot stop itself;
  * the image's exit status arrives through semihosting SYS_EXIT_EXTENDED (see semihost.c);
  * a suite passes when the status is 0 AND Unity's summary line is present with 0 failures;
  * 123 = over its instruction budget (hang or too slow; the test case is named),
    124 = wall-clock backstop, 125 = CPU fault (startup.c), anything else = failures/crash;
  * the per-test outcomes (PASS/FAIL/IGNORE of every RUN_TEST) are compared with the host build
    of the same real type: any difference is reported and fails the run.
Before the suites, five self-test images prove that this harness can see a pass, an assertion
failure, a CPU fault, a hang (stopped by the watchdog, named) and a guest with interrupts masked
(stopped by the wall-clock backstop).
Standard library only.
"""
import argparse
import os
import re
import subprocess
import sys

RESULT_RE = re.compile(r"^(?P<file>[^:\s]+):(?P<line>\d+):(?P<test>\w+):(?P<st>PASS|FAIL|IGNORE)\b")
SUMMARY_RE = re.compile(r"^(\d+) Tests (\d+) Failures (\d+) Ignored")
QEMU_FLAGS = ["-nographic", "-monitor", "none", "-serial", "none", "-icount", "shift=0"]
WATCHDOG_RE = re.compile(r"^watchdog: (\d+) instructions in total; longest test case (\S+): (\d+)")
BUDGET_RE = re.compile(r"\*\*\* INSTRUCTION BUDGET EXCEEDED: (\S+)")
WD_EXIT = 123  # watchdog.h GK_WD_EXIT


def read_budgets(path):
    """test_budgets.txt: `BOARD SUITE TEST MAX_INSTRUCTIONS` ('*' matches any); later lines win."""
    rules = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            p = line.split()
            if len(p) != 4:
                raise SystemExit("%s:%d: want 'BOARD SUITE TEST MAX'" % (path, n))
            rules.append((p[0], p[1], p[2], int(float(p[3]))))
    return rules


def budget_args(rules, board, suite):
    """The watchdog's command line for one image: wd=<default> and wd.<test>=<n>."""
    default, per_test = None, {}
    for b, s, t, n in rules:
        if b not in ("*", board) or s not in ("*", suite):
            continue
        if t == "*":
            default = n
        else:
            per_test[t] = n
    args = [suite] + (["wd=%d" % default] if default is not None else [])
    args += ["wd.%s=%d" % kv for kv in sorted(per_test.items())]
    return args


def run(cmd, timeout_s):
    """Runs cmd under coreutils timeout; returns (status, text)."""
    full = ["timeout", str(timeout_s)] + cmd
    p = subprocess.run(full, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    return p.returncode, p.stdout.decode("utf-8", "replace")


def parse(text):
    outcomes = {}
    summary = None
    for line in text.splitlines():
        m = RESULT_RE.match(line)
        if m:
            outcomes[m.group("test")] = m.group("st")
        s = SUMMARY_RE.match(line)
        if s:
            summary = tuple(int(x) for x in s.groups())
    return outcomes, summary


def describe(status):
    return {0: "ok", WD_EXIT: "OVER INSTRUCTION BUDGET", 124: "WALL-CLOCK BACKSTOP",
            125: "CPU FAULT", 126: "UNEXPECTED EXCEPTION"}.get(status, "status %d" % status)


def qemu_cmd(qemu, machine, elf, wd_args):
    semi = "enable=on,target=native" + "".join(",arg=" + a for a in wd_args)
    return [qemu, "-M", machine] + QEMU_FLAGS + ["-semihosting-config", semi, "-kernel", elf]


def selftests(qemu, name, machine, elf_dir, backstop):
    """The harness must distinguish pass, failure, fault, a hang (watchdog) and a guest that
    cannot stop itself (interrupts masked: the wall-clock backstop)."""
    hang_budget = 200000000  # instructions: well under a second of emulation
    expect = [("PASS", 0, backstop), ("FAIL", 1, backstop), ("FAULT", 125, backstop),
              ("HANG", WD_EXIT, backstop), ("STUCK", 124, 5)]
    ok = True
    for kind, want, tmo in expect:
        elf = os.path.join(elf_dir, "selftest_%s.elf" % kind)
        status, text = run(qemu_cmd(qemu, machine, elf,
                                    ["selftest_" + kind, "wd=%d" % hang_budget]), tmo)
        _, summary = parse(text)
        good = status == want
        if kind == "PASS":
            good = good and summary is not None and summary[1] == 0
        if kind == "FAIL":
            good = good and summary is not None and summary[1] == 1
        if kind == "FAULT":
            good = good and "CPU FAULT" in text
        if kind == "HANG":
            m = BUDGET_RE.search(text)
            good = good and m is not None and m.group(1) == "test_must_hang"
        print("  harness self-test %-5s: exit %3d (want %3d) %s" % (kind, status, want,
                                                                   "ok" if good else "BROKEN"))
        if not good:
            ok = False
            sys.stdout.write(text[-2000:])
    return ok


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--timeout", type=int, default=600,
                    help="wall-clock backstop per emulator run, seconds")
    ap.add_argument("--budgets", required=True, help="per-test instruction budgets")
    ap.add_argument("--target", action="append", required=True)
    ap.add_argument("--tests", action="append", default=[],
                    help="test names of the preceding --target (one per --target)")
    ap.add_argument("--excluded", action="append", default=[],
                    help="tests left out on the preceding --target")
    args = ap.parse_args(argv)
    if len(args.tests) != len(args.target):
        ap.error("give one --tests per --target")
    rules = read_budgets(args.budgets)
    all_ok = True
    table = []
    for ti, spec in enumerate(args.target):
        tests = args.tests[ti].split()
        excluded = args.excluded[ti].split() if ti < len(args.excluded) else []
        name, machine, elf_dir, host_dir, label = spec.split(":", 4)
        print("== target-test %s (%s) on qemu %s" % (name, label, machine))
        if not selftests(args.qemu, name, machine, elf_dir, args.timeout):
            all_ok = False
        for t in tests:
            elf = os.path.join(elf_dir, t + ".elf")
            status, text = run(qemu_cmd(args.qemu, machine, elf, budget_args(rules, name, t)),
                               args.timeout)
            with open(os.path.join(elf_dir, t + ".log"), "w") as f:
                f.write(text)
            with open(os.path.join(elf_dir, t + ".icount"), "w") as f:
                f.write("".join(l + "\n" for l in text.splitlines()
                                if l.startswith("watchdog: test ")))
            outcomes, summary = parse(text)
            fails = [l for l in text.splitlines()
                     if ":FAIL" in l or "CPU FAULT" in l or "INSTRUCTION BUDGET" in l]
            ok = status == 0 and summary is not None and summary[1] == 0
            sumtxt = ("%d Tests %d Failures %d Ignored" % summary) if summary else "no Unity summary"
            # Outcome parity with the host build of the same real type.
            parity = "host: n/a"
            host_bin = os.path.join(host_dir, t)
            if os.path.exists(host_bin):
                hstatus, htext = run([host_bin], args.timeout)
                houtcomes, _ = parse(htext)
                diff = sorted(k for k in set(outcomes) | set(houtcomes)
                              if outcomes.get(k) != houtcomes.get(k))
                real_diff = [k for k in diff if k in outcomes]
                if diff and not real_diff and status == 124:
                    ok = False
                    parity = ("stopped after %d of %d tests; those have the same outcomes as "
                              "host" % (len(outcomes), len(houtcomes)))
                elif diff:
                    ok = False
                    parity = "host DIFFERS: " + ", ".join(
                        "%s target=%s host=%s" % (k, outcomes.get(k, "-"), houtcomes.get(k, "-"))
                        for k in diff)
                else:
                    parity = "same outcomes as host (%d tests)" % len(houtcomes)
            else:
                parity = "host binary %s missing" % host_bin
                ok = False
            wd = None
            for line in text.splitlines():
                w = WATCHDOG_RE.match(line)
                if w:
                    wd = w
            over = BUDGET_RE.search(text)
            if over or status == 124:
                ok = False
                why = ("%s ran past its instruction budget" % over.group(1) if over else
                       "stopped by the %d s wall-clock backstop" % args.timeout)
                parity = "%s (%d test cases reported before)" % (why, len(outcomes))
            icount = ("%.3g insns, longest %s %.3g" % (int(wd.group(1)), wd.group(2),
                                                       int(wd.group(3)))) if wd else "icount n/a"
            print("  %-20s %-32s %-9s %s; %s" % (t, sumtxt, describe(status) if status else
                                                 ("OK" if ok else "FAIL"), icount, parity))
            for l in fails[:20]:
                print("      " + l)
            if not ok:
                all_ok = False
            table.append((name, t, summary, status, ok))
        for t in excluded:
            print("  %-28s excluded on %s: data does not fit (TGT_EXCLUDE_%s in target.mk)"
                  % (t, name, name))
    n_ok = sum(1 for r in table if r[4])
    print("target-test: %d/%d suites passed on target%s" % (n_ok, len(table),
                                                            "" if all_ok else " -- FAILED"))
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
