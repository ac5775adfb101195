"""`gyrokit cvg` end to end: the printed states against scipy's DOP853 (rtol 1e-12) integrating
eq. (1) directly, segment by segment (so the kinks/steps of the rate are resolved), with the
velocity impulse K*dW*J*x applied at rate steps of the stepwise methods. Plus the CSV/usage
error handling (exit 3 with the line number, exit 2 for usage errors)."""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gkpaths import CLI

K0 = -0.8
OM0 = 6.0 / math.sqrt(5.0)


def _rhs(K, om, w0, c, ta):
    def f(t, s):
        W = w0 + c * (t - ta)
        a = om * om - W * W
        return [s[2], s[3], -a * s[0] - 2 * K * W * s[3] - K * c * s[1],
                -a * s[1] + 2 * K * W * s[2] + K * c * s[0]]
    return f


def reference(t, w, x0, method, K=K0, om=OM0, t_out=None):
    """x at the knots (after any jump) or at t_out, by DOP853 on eq. (1) per segment."""
    t = np.asarray(t, float)
    w = np.asarray(w, float)
    if method == "linear":
        a, b = w[:-1], w[1:]
    elif method == "step":
        a = b = w[:-1]
    else:
        a = b = 0.5 * (w[:-1] + w[1:])
    s = np.array(x0, float)
    rows = [s.copy()]
    dense = []
    for j in range(t.size - 1):
        c = (b[j] - a[j]) / (t[j + 1] - t[j])
        sol = solve_ivp(_rhs(K, om, a[j], c, t[j]), (t[j], t[j + 1]), s, method="DOP853",
                        rtol=1e-12, atol=1e-14, dense_output=True)
        dense.append(sol.sol)
        s = sol.y[:, -1].copy()
        if j + 1 < t.size - 1:
            # rate step at the knot: v += K (W_after - W_before) J x, J x = (-x2, x1)
            dw = a[j + 1] - b[j]
            s[2] -= K * dw * s[1]
            s[3] += K * dw * s[0]
        rows.append(s.copy())
    if t_out is None:
        return np.array(rows)
    out = []
    for to in t_out:
        j = min(int(np.searchsorted(t, to, side="right")) - 1, t.size - 2)
        v = dense[j](to)
        out.append(v)
    return np.array(out)


def _run(exe, args, csv_text, tmp_path):
    f = tmp_path / "rate.csv"
    f.write_text(csv_text)
    return subprocess.run([str(exe), "cvg", *args, str(f)], capture_output=True, text=True,
                          timeout=60)


def _parse(out):
    lines = out.strip().splitlines()
    assert lines[0] == "t,x1,x2,v1,v2"
    return np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


def _profile(seed=3):
    rng = np.random.default_rng(seed)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 1.5, 14))])
    w = 1.0 - np.exp(-0.5 * t) + 0.3 * np.sin(1.7 * t)
    return t, w


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("method", ["linear", "step", "step-mid"])
def test_cli_matches_dop853(real, method, tmp_path):
    exe = CLI[real]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    t, w = _profile()
    csv = "t,omega\n" + "".join(f"{a:.17g},{b:.17g}\n" for a, b in zip(t, w))
    x0 = [0.9, -0.1, 0.2, 0.3]
    p = _run(exe, ["--method", method, "--x0", ",".join(map(str, x0))], csv, tmp_path)
    assert p.returncode == 0, p.stderr
    got = _parse(p.stdout)
    # x0's velocity is at the rate of the first segment at t0
    ref = reference(t, w, x0, method)
    assert got.shape == (t.size, 5)
    np.testing.assert_array_equal(got[:, 0], t)
    # scale: |x| ~ 1, |v| ~ omega; DOP853 at rtol 1e-12 over ~15 segments is good to ~1e-10;
    # float: input rounding (~6e-8 relative in t, W) times the phase ~ omega*t ~ 40 -> 1e-5
    tol = 1e-9 if real == "double" else 5e-5
    scale = np.array([1.0, 1.0, OM0, OM0])
    err = np.max(np.abs(got[:, 1:] - ref) / scale)
    assert err < tol, (method, err)


@pytest.mark.parametrize("method", ["linear", "step"])
def test_cli_dt_output_inside_segments(method, tmp_path):
    exe = CLI["double"]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    t, w = _profile(5)
    csv = "t,omega\n" + "".join(f"{a:.17g},{b:.17g}\n" for a, b in zip(t, w))
    dt = 0.37
    p = _run(exe, ["--method", method, "--dt", str(dt), "--K", "-0.7", "--omega", "2.5"], csv,
             tmp_path)
    assert p.returncode == 0, p.stderr
    got = _parse(p.stdout)
    n = int(math.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
    assert got.shape == (n, 5)
    np.testing.assert_allclose(got[:, 0], t[0] + dt * np.arange(n), rtol=0, atol=1e-12)
    ref = reference(t, w, [1, 0, 0, 0], method, K=-0.7, om=2.5, t_out=got[:, 0])
    # dense output of DOP853 is ~1e-10 accurate between its steps
    err = np.max(np.abs(got[:, 1:] - ref) / np.array([1, 1, 2.5, 2.5]))
    assert err < 1e-8, err


def test_cli_velocity_after_jump_at_knots(tmp_path):
    """step method: at an interior knot the printed velocity is the one after the rate step."""
    exe = CLI["double"]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    csv = "t,omega\n0,0\n1,2\n2,2\n"
    p = _run(exe, ["--method", "step"], csv, tmp_path)
    assert p.returncode == 0, p.stderr
    got = _parse(p.stdout)
    # on [0,1) W = 0: x1 = cos(om t), x2 = 0; at t = 1 the rate steps 0 -> 2:
    # v2 jumps by K*2*x1 (J x = (-x2, x1))
    x1 = math.cos(OM0)
    assert abs(got[1, 1] - x1) < 1e-14
    assert abs(got[1, 3] - (-OM0 * math.sin(OM0))) < 1e-13
    assert abs(got[1, 4] - K0 * 2.0 * x1) < 1e-13


@pytest.mark.parametrize("text,line,msg", [
    ("t,w\n0,0\n1,0\n", 1, "header"),
    ("t,omega\n0,0\n1,abc\n", 3, "not a finite number"),
    ("t,omega\n0,0\n1,0\n1,0\n", 4, "strictly increasing"),
    ("t,omega\n0,0\n1\n", 3, "two fields"),
    ("t,omega\n0,0\n", 2, "two knots"),
    ("t,omega\n0,0\n\n2,0\n", 3, "empty line"),
    ("t,omega\n0,0\n1,nan\n", 3, "not a finite number"),
    ("t,omega\n0,0\n1,1,2\n", 3, "two fields"),
])
def test_cli_bad_files_name_the_line(text, line, msg, tmp_path):
    exe = CLI["double"]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    p = _run(exe, [], text, tmp_path)
    assert p.returncode == 3
    assert f"rate.csv:{line}:" in p.stderr and msg in p.stderr, p.stderr
    assert p.stdout == ""


def test_cli_numerical_error_exit_3(tmp_path):
    exe = CLI["double"]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    p = _run(exe, [], "t,omega\n0,0\n1,0\n101,60\n", tmp_path)
    assert p.returncode == 3
    assert "rate.csv:4:" in p.stderr and "overflow" in p.stderr, p.stderr


@pytest.mark.parametrize("args", [
    ["--method", "cubic"], ["--K", "2"], ["--omega", "0"], ["--x0", "1,2,3"], ["--dt", "-1"],
    ["--bogus"], ["--K"], ["--dt", "nan"],
])
def test_cli_usage_errors(args, tmp_path):
    exe = CLI["double"]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    p = _run(exe, args, "t,omega\n0,0\n1,0\n", tmp_path)
    assert p.returncode == 2, (args, p.stderr)
    assert "gyrokit cvg" in p.stderr


def test_cli_missing_file_and_help():
    exe = CLI["double"]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    p = subprocess.run([str(exe), "cvg"], capture_output=True, text=True, timeout=30)
    assert p.returncode == 2
    p = subprocess.run([str(exe), "cvg", "--help"], capture_output=True, text=True, timeout=30)
    assert p.returncode == 0 and "RATE.csv" in p.stdout
