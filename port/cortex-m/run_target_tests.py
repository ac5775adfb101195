#!/usr/bin/env python3
"""Run the Unity test images under qemu-system-arm and check them.

For every target (name:machine:elf_dir:host_test_dir:label) and every test name:
  * run `timeout T qemu-system-arm -M machine ... -kernel elf_dir/<test>.elf`;
  * the image's exit status arrives through semihosting SYS_EXIT_EXTENDED (see semihost.c);
  * a suite passes when the status is 0 AND Unity's summary line is present with 0 failures;
  * 124 = timed out (hang), 125 = CPU fault (startup.c), anything else = failures/crash;
  * the per-test outcomes (PASS/FAIL/IGNORE of every RUN_TEST) are compared with the host build
    of the same real type: any difference is reported and fails the run.
Before the suites, four self-test images prove that this harness can see a pass, an assertion
failure, a CPU fault and a hang.
Standard library only.
"""
import argparse
import os
import re
import subprocess
import sys

RESULT_RE = re.compile(r"^(?P<file>[^:\s]+):(?P<line>\d+):(?P<test>\w+):(?P<st>PASS|FAIL|IGNORE)\b")
SUMMARY_RE = re.compile(r"^(\d+) Tests (\d+) Failures (\d+) Ignored")
QEMU_FLAGS = ["-nographic", "-monitor", "none", "-serial", "none",
              "-semihosting-config", "enable=on,target=native"]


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
    return {0: "ok", 124: "TIMEOUT", 125: "CPU FAULT", 126: "UNEXPECTED EXCEPTION"}.get(
        status, "status %d" % status)


def qemu_cmd(qemu, machine, elf):
    return [qemu, "-M", machine] + QEMU_FLAGS + ["-kernel", elf]


def selftests(qemu, name, machine, elf_dir):
    """The harness must distinguish pass, failure, fault and hang."""
    expect = [("PASS", 0, 60), ("FAIL", 1, 60), ("FAULT", 125, 60), ("HANG", 124, 3)]
    ok = True
    for kind, want, tmo in expect:
        elf = os.path.join(elf_dir, "selftest_%s.elf" % kind)
        status, text = run(qemu_cmd(qemu, machine, elf), tmo)
        _, summary = parse(text)
        good = status == want
        if kind == "PASS":
            good = good and summary is not None and summary[1] == 0
        if kind == "FAIL":
            good = good and summary is not None and summary[1] == 1
        if kind == "FAULT":
            good = good and "CPU FAULT" in text
        print("  harness self-test %-5s: exit %3d (want %3d) %s" % (kind, status, want,
                                                                   "ok" if good else "BROKEN"))
        if not good:
            ok = False
            sys.stdout.write(text[-2000:])
    return ok


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--timeout", type=int, default=60)
    ap.add_argument("--target", action="append", required=True)
    ap.add_argument("--tests", action="append", default=[],
                    help="test names of the preceding --target (one per --target)")
    ap.add_argument("--excluded", action="append", default=[],
                    help="tests left out on the preceding --target")
    args = ap.parse_args(argv)
    if len(args.tests) != len(args.target):
        ap.error("give one --tests per --target")
    all_ok = True
    table = []
    for ti, spec in enumerate(args.target):
        tests = args.tests[ti].split()
        excluded = args.excluded[ti].split() if ti < len(args.excluded) else []
        name, machine, elf_dir, host_dir, label = spec.split(":", 4)
        print("== target-test %s (%s) on qemu %s" % (name, label, machine))
        if not selftests(args.qemu, name, machine, elf_dir):
            all_ok = False
        for t in tests:
            elf = os.path.join(elf_dir, t + ".elf")
            status, text = run(qemu_cmd(args.qemu, machine, elf), args.timeout)
            with open(os.path.join(elf_dir, t + ".log"), "w") as f:
                f.write(text)
            outcomes, summary = parse(text)
            fails = [l for l in text.splitlines() if ":FAIL" in l or "CPU FAULT" in l]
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
            print("  %-28s %-38s %-9s %s" % (t, sumtxt, describe(status) if status else
                                              ("OK" if ok else "FAIL"), parity))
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
