"""Long stateful property runs (make test-long): every host_tests/test_prop_<module>.c with
1e6 calls per module (the fast suite runs 2e4), in both real types. Asserts the C test passes
and prints its summary lines (calls per module, statuses, samples/frames consumed)."""

from __future__ import annotations

import re
import subprocess

import pytest

from gkpaths import ROOT

CALLS = 1_000_000
MODULES = sorted(p.stem.removeprefix("test_prop_") for p in (ROOT / "host_tests").glob("test_prop_*.c"))
SUMMARY = re.compile(r"INFO: (.*calls.*)")


def test_every_module_has_a_property_test():
    assert {"cvg", "tfg", "frame", "fm"} <= set(MODULES)


@pytest.mark.slow
@pytest.mark.parametrize("build", ["build", "build/float"])
@pytest.mark.parametrize("module", MODULES)
def test_one_million_calls(build, module):
    exe = ROOT / build / "tests" / f"test_prop_{module}"
    if not exe.exists():
        pytest.fail(f"{exe} not built (make test-long builds it)")
    proc = subprocess.run([str(exe), str(CALLS)], cwd=ROOT, capture_output=True, text=True,
                          timeout=1800)
    out = proc.stdout + proc.stderr
    for line in SUMMARY.findall(out):
        print(build, line)
    assert proc.returncode == 0, out[-3000:]
    assert re.search(r"^\d+ Tests 0 Failures", out, re.M), out[-3000:]
    counts = [int(n) for n in re.findall(r"INFO: [^:]*: (\d+) calls", out)]
    assert counts, out[-3000:]
    # every sequence ran (the frame test skips a delivery while its channel is empty)
    assert all(n >= 0.9 * CALLS for n in counts), counts
