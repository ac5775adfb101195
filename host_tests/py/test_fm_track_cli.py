"""`gyrokit fm-track`: CSV t,x,y in (stdin or a file), t,f1_hz,f2_hz,locked out, exit codes."""

import io
import subprocess

import numpy as np
import pytest

from gkpaths import CLI
from gyrosim import binding
from gyrosim.fm_track import c as ftc
from gyrosim.fm_track import signals as S

REALS = [r for r in ("double", "float") if CLI[r].exists() and binding.available(r)]
pytestmark = pytest.mark.skipif(not REALS, reason="CLI not built")

FS = 100000.0
F1, F2 = 5230.25, 5080.5


def run(real, args, stdin=None):
    return subprocess.run([str(CLI[real]), "fm-track", *args], input=stdin, capture_output=True,
                          text=True, timeout=120)


def csv_of(t, x, y):
    buf = io.StringIO()
    buf.write("t,x,y\n")
    for a, b, c in zip(t, x, y):
        buf.write(f"{float(a)!r},{float(b)!r},{float(c)!r}\n")
    return buf.getvalue()


@pytest.fixture(scope="module")
def signal():
    n = int(FS * 0.5)
    p = S.pickoffs(FS, n, S.Tone(F1, 1.0, 0.2), S.Tone(F2, 0.5, 0.9), leak=0.05, snr_db=80)
    t = np.arange(n) / FS
    return t, p


@pytest.mark.parametrize("real", REALS)
def test_cli_matches_library_and_truth(real, signal, tmp_path):
    t, p = signal
    text = csv_of(t, p.x, p.y)
    r = run(real, ["--fs", repr(FS), "--f1", "5231", "--f2", "5079", "--bw", "20", "--decim", "10"],
            text)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "t,f1_hz,f2_hz,locked"
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    assert rows.shape == (len(t) // 10, 4)
    # t column: the input row that completed each output
    assert np.array_equal(rows[:, 0], t[9::10])
    # the same numbers as the library (%.17g round-trips a double exactly)
    tr = ftc.CTracker(real, fs_hz=FS, f_hz=[5231.0, 5079.0], bw_hz=20.0, decim=10, modes=2)
    out = tr.process(p.x.astype(np.float64), p.y.astype(np.float64))
    assert np.array_equal(rows[:, 1], out.f_hz[:, 0]) and np.array_equal(rows[:, 2], out.f_hz[:, 1])
    assert np.array_equal(rows[:, 3], out.locked)
    tol = {"double": 1e-6, "float": 2e-6}[real]
    assert rows[-1, 3] == 1
    assert abs(rows[-2000:, 1].mean() - F1) / F1 < tol
    assert abs(rows[-2000:, 2].mean() - F2) / F2 < tol
    # a file argument gives the same output
    f = tmp_path / "in.csv"
    f.write_text(text)
    r2 = run(real, ["--fs", repr(FS), "--f1", "5231", "--f2", "5079", "--bw", "20", str(f)])
    assert r2.returncode == 0 and r2.stdout == r.stdout


@pytest.mark.parametrize("args", [
    [],                                               # required options missing
    ["--fs", "1e5", "--f1", "5000"],                  # --f2 missing
    ["--fs", "1e5", "--f1", "5000", "--f2", "abc"],   # not a number
    ["--fs", "1e5", "--f1", "5000", "--f2", "5100", "--decim", "0"],
    ["--fs", "1e5", "--f1", "5000", "--f2", "5100", "--bw", "1000"],  # bw > fout/20
    ["--fs", "1e5", "--f1", "5000", "--f2", "5100", "--wrong", "1"],
])
def test_usage_errors(args):
    r = run(REALS[0], args, "t,x,y\n")
    assert r.returncode == 2
    assert "fm-track" in r.stderr


def test_missing_file_names_it_and_the_reason():
    r = run(REALS[0], ["--fs", "1e5", "--f1", "5000", "--f2", "5100", "/nonexistent/in.csv"],
            "t,x,y\n")
    assert r.returncode == 3
    assert "'/nonexistent/in.csv': No such file or directory" in r.stderr


def test_help():
    r = run(REALS[0], ["--help"])
    assert r.returncode == 0 and "--decim" in r.stdout and "t,f1_hz,f2_hz,locked" in r.stdout


@pytest.mark.parametrize("bad,line", [
    ("t,x,y\n0,1,0\n1e-5,1,zz\n", 3),
    ("t,x,y\n0,1,0\n1e-5,1\n", 3),
    ("t,x,y\n0,1,0\n1e-5,nan,0\n", 3),
    ("t,sense\n0,1\n", 1),
])
def test_input_errors_name_the_line(bad, line):
    r = run(REALS[0], ["--fs", "1e5", "--f1", "5000", "--f2", "5100"], bad)
    assert r.returncode == 3
    assert f"<stdin>:{line}:" in r.stderr
