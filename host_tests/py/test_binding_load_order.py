"""The per-module bindings share one FFI per real type: any load order and any call order works.

Each case runs in a fresh interpreter (import order matters only on first load): it imports the
bindings in one order, then calls every module in every order of the modules, each call
checked against a value known without the library. Before the bindings were built from the
headers, calling the CVG binding, then the bridge's own CVG wrapper, then the CVG binding again
raised ctypes.ArgumentError (both set argtypes on one cached CDLL).
"""

import itertools
import subprocess
import sys
import textwrap

import pytest

from gkpaths import ROOT

# module -> a call that must give a known result (independent of the library: closed forms)
EXERCISE = {
    "gyrosim.cvg.c": """
        import math
        c = mod.Cvg(K=-0.8, omega=2.0, real=REAL).set_state(0.0, (1.0, 0.0, 0.0, 0.0), 0.0)
        c.step(0.25, 0.0)     # rate 0: x1 = cos(omega t)
        assert abs(c.get()[0] - math.cos(0.5)) < 1e-6, c.get()
    """,
    "gyrosim.tfg.c": """
        cap = mod.CCap(1e-18, 2e-6, 6e-6, real=REAL).ok()
        g = 4 * 1e-18 * (1 / 2e-6**2 - 1 / 6e-6**2)   # small-signal gain of tfg.h
        assert abs(cap.gain() - g) <= 1e-6 * g, cap.gain()
    """,
    "gyrosim.can.c": """
        assert mod.crc8_h2f(b"123456789", real=REAL) == 0xDF   # CRC-8H2F (AUTOSAR) check value
    """,
}
try:
    import gyrosim.fm_track.c  # noqa: F401
    EXERCISE["gyrosim.fm_track.c"] = """
        tr = mod.CTracker(REAL, fs_hz=200e3, f_hz=(10e3, 10.1e3))
        f, amp, lock = tr.get(0)   # before any sample: the configured guess
        assert abs(f - 10e3) < 1e-2, f
    """
except ImportError:
    pass
try:
    import gyrosim.fm.c  # noqa: F401
    EXERCISE["gyrosim.fm.c"] = """
        import math
        fm = mod.Fm(dict(omega1=1000.0, omega2=1000.0, c1=2.0, c2=0.0, c3=2.0, c4=0.0), REAL,
                    check=True)
        st, wn1, wn2 = fm.forward(0.0)   # at rest the natural frequencies are omega1, omega2
        assert st == 0 and abs(wn1 - 1000.0) < 1e-3 and abs(wn2 - 1000.0) < 1e-3, (wn1, wn2)
    """
except ImportError:  # the FM binding is not a module of this tree
    pass

MODULES = sorted(EXERCISE)


def _script(first: str, real: str) -> str:
    order = [first] + [m for m in MODULES if m != first]
    lines = ["import importlib", f"REAL = {real!r}", "mods = {}"]
    lines += [f"mods[{m!r}] = importlib.import_module({m!r})" for m in order]
    lines += [f"def ex_{i}(mod):\n" + textwrap.indent(textwrap.dedent(EXERCISE[m]).strip(), "    ")
              for i, m in enumerate(MODULES)]
    lines += [f"ex_{MODULES.index(m)}(mods[{m!r}])"
              for perm in itertools.permutations(MODULES) for m in perm]
    return "\n".join(lines + ["print('ok')"])


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("first", MODULES)
def test_any_load_and_call_order(first, real):
    proc = subprocess.run([sys.executable, "-c", _script(first, real)], cwd=ROOT / "tools",
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr[-2000:]
