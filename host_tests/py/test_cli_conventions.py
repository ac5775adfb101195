"""The host CLI's conventions, on every subcommand (port/cli/cli_util.h):
`--opt value` and `--opt=value`, `-h`/`--help`/`--version`, `-` for stdin, errors that name the
file and the system's reason, every write checked (exit 3 when stdout is /dev/full), subnormal
numbers accepted as finite input, %.17g output (fm --rate -> fm --freqs round trip), and the
t column of tfg-demod checked against --fs."""

import math
import os
import random
import subprocess

import pytest

from gkpaths import CLI

REALS = [r for r in ("double", "float") if CLI[r].exists()]
FULL = "/dev/full"
needs_full = pytest.mark.skipif(not os.path.exists(FULL), reason="no /dev/full")

FM_MODEL = ["--omega1", "1000", "--omega2", "1010", "--c1", "0.8", "--c2", "0.1", "--c3", "0.8",
            "--c4", "0.1"]


def run(real, cmd, args, stdin="", stdout=None):
    kw = {"stdout": stdout} if stdout is not None else {"stdout": subprocess.PIPE}
    return subprocess.run([str(CLI[real]), cmd, *args], input=stdin, stderr=subprocess.PIPE,
                          text=True, timeout=60, **kw)


def tfg_csv(n=64, fs=1e5, f0=1e4):
    return "t,sense\n" + "".join(f"{k / fs!r},{math.cos(2 * math.pi * f0 * k / fs)!r}\n"
                                 for k in range(n))


def fmt_csv(n=200, fs=1e5):
    return "t,x,y\n" + "".join(f"{k / fs!r},{math.cos(2 * math.pi * 5000 * k / fs)!r},"
                               f"{math.cos(2 * math.pi * 5100 * k / fs)!r}\n" for k in range(n))


# command -> (options with values, the input given on stdin or as a file, or None)
SPECS = {
    "cvg": (["--method", "step", "--K", "-0.8", "--dt", "0.25"], "t,omega\n0,1\n1,0.5\n2,2\n"),
    "tfg-demod": (["--fs", "1e5", "--f0", "1e4", "--cutoff", "100", "--decim", "2"], tfg_csv()),
    "fm-track": (["--fs", "1e5", "--f1", "5000", "--f2", "5100", "--decim", "10"], fmt_csv()),
    "fm": (FM_MODEL + ["--rate", "10"], None),
}
ALL = list(SPECS) + ["can-stream"]


def equals_form(opts):
    """--a 1 --b 2 -> --a=1 --b=2"""
    out, i = [], 0
    while i < len(opts):
        out.append(f"{opts[i]}={opts[i + 1]}")
        i += 2
    return out


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cmd", ALL)
def test_help_version_and_option_errors(real, cmd):
    for h in ("-h", "--help"):
        p = run(real, cmd, [h])
        assert p.returncode == 0 and f"usage: gyrokit {cmd}" in p.stdout, p.stderr
        assert "--opt=value" in p.stdout and "--version" in p.stdout
    p = run(real, cmd, ["--version"])
    assert p.returncode == 0 and p.stdout == f"gyrokit {cmd} 0.1.0 (real type {real})\n"
    p = run(real, cmd, ["--bogus=1"])
    assert p.returncode == 2 and f"gyrokit {cmd}: unknown option: '--bogus=1'" in p.stderr
    p = run(real, cmd, ["-q"])
    assert p.returncode == 2 and "unknown option: '-q'" in p.stderr
    last = {"cvg": "--dt", "tfg-demod": "--fs", "fm-track": "--fs", "fm": "--c1",
            "can-stream": "--channel"}[cmd]
    p = run(real, cmd, [last])
    assert p.returncode == 2 and f"option needs a value: '{last}'" in p.stderr
    p = run(real, cmd, ["--help=3"])
    assert p.returncode == 2 and "option takes no value: '--help=3'" in p.stderr


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cmd", list(SPECS))
def test_equals_form_and_stdin_dash(real, cmd, tmp_path):
    opts, data = SPECS[cmd]
    if data is None:  # fm: the value itself, and '-' reads the values from stdin
        a = run(real, cmd, opts)
        b = run(real, cmd, equals_form(opts))
        c = run(real, cmd, opts[:-1] + ["-"], stdin="10\n")
    else:
        f = tmp_path / "in.csv"
        f.write_text(data)
        a = run(real, cmd, opts + [str(f)])
        b = run(real, cmd, equals_form(opts) + ["-"], stdin=data)
        # no operand: stdin (cvg requires its RATE.csv operand, '-' for stdin)
        c = run(real, cmd, opts + (["-"] if cmd == "cvg" else []), stdin=data)
    assert a.returncode == 0, a.stderr
    assert a.stdout.count("\n") >= 1
    assert b.returncode == 0 and b.stdout == a.stdout, b.stderr
    assert c.returncode == 0 and c.stdout == a.stdout, c.stderr


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cmd", ["cvg", "tfg-demod", "fm-track"])
def test_missing_file_named_with_the_reason(real, cmd, tmp_path):
    opts, _ = SPECS[cmd]
    p = run(real, cmd, opts + [str(tmp_path / "nofile.csv")])
    assert p.returncode == 3
    assert f"gyrokit {cmd}: cannot open '{tmp_path / 'nofile.csv'}': No such file or directory" \
        in p.stderr
    d = tmp_path / "adir"
    d.mkdir()
    p = run(real, cmd, opts + [str(d)])
    assert p.returncode == 3 and str(d) in p.stderr and "Is a directory" in p.stderr


@needs_full
@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cmd", ALL)
def test_full_stdout_is_an_error(real, cmd):
    with open(FULL, "w") as full:
        for args, data in ([["--help"], ""], [["--version"], ""]) + (
                ([SPECS[cmd][0] + (["-"] if SPECS[cmd][1] else []), SPECS[cmd][1] or ""],)
                if cmd in SPECS else ()):
            p = run(real, cmd, args, stdin=data, stdout=full)
            assert p.returncode == 3, (args, p.stderr)
            assert f"gyrokit {cmd}: cannot write standard output: No space left on device" \
                in p.stderr


@needs_full
def test_full_stdout_top_level():
    with open(FULL, "w") as full:
        for args in (["--help"], ["--version"]):
            p = subprocess.run([str(CLI["double"]), *args], stdout=full, stderr=subprocess.PIPE,
                               text=True, timeout=30)
            assert p.returncode == 3 and "cannot write standard output" in p.stderr


@needs_full
@pytest.mark.parametrize("real", REALS)
def test_full_stdout_fm_batch_stops(real):
    with open(FULL, "w") as full:
        p = run(real, "fm", FM_MODEL + ["--batch", "--rate"],
                stdin="".join(f"{k}\n" for k in range(20000)), stdout=full)
    assert p.returncode == 3 and "No space left on device" in p.stderr


@pytest.mark.parametrize("real", REALS)
def test_subnormal_accepted_overflow_and_nan_rejected(real):
    # in CSV data
    p = run(real, "cvg", ["-"], stdin="t,omega\n0,1e-310\n1,1\n")
    assert p.returncode == 0, p.stderr
    p = run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4"],
            stdin="t,sense\n0,1e-310\n1e-5,-4.9e-324\n")
    assert p.returncode == 0, p.stderr
    p = run(real, "fm-track", SPECS["fm-track"][0], stdin="t,x,y\n0,1e-310,2.2e-308\n")
    assert p.returncode == 0, p.stderr
    # in option values and in fm's inputs
    p = run(real, "cvg", ["--x0", "1,1e-310,0,0", "-"], stdin="t,omega\n0,1\n1,1\n")
    assert p.returncode == 0, p.stderr
    p = run(real, "fm", FM_MODEL + ["--rate", "1e-310"])
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "1000,1010"
    p = run(real, "fm", FM_MODEL + ["--freq-tol", "1e-310", "--rate", "1"])
    assert p.returncode == 0, p.stderr
    # overflow and NaN are not finite numbers
    for bad in ("1e999", "nan", "inf", "-1e400"):
        p = run(real, "fm", FM_MODEL + ["--rate", bad])
        assert p.returncode == 3 and "not a finite rate" in p.stderr, bad
        p = run(real, "cvg", ["-"], stdin=f"t,omega\n0,{bad}\n1,1\n")
        assert p.returncode == 3 and "<stdin>:2: not a finite number" in p.stderr, bad


@pytest.mark.parametrize("real", REALS)
def test_fm_rate_output_round_trips_through_freqs(real):
    """--rate prints %.17g (a double reads back exactly; a float's value is printed exactly),
    and the default --freq-tol (0 plus the 32-ulp rounding allowance of the consistency test)
    accepts the pair: --freqs gives the rate back."""
    rng = random.Random(15)
    models = [FM_MODEL,
              ["--omega1", "125663.7", "--omega2", "125700", "--c1", "0.9", "--c2", "-0.2",
               "--c3", "0.85", "--c4", "0.05"],
              ["--omega1", "6283.2", "--omega2", "6283.2", "--c1", "1", "--c2", "0", "--c3", "1",
               "--c4", "0"]]
    eps = {"double": 2.0 ** -52, "float": 2.0 ** -23}[real]
    for m in models:
        rates = [10 ** rng.uniform(-1, 2.5) for _ in range(300)]
        p = run(real, "fm", m + ["--batch", "--rate"], stdin="".join(f"{w!r}\n" for w in rates))
        assert p.returncode == 0, p.stderr
        q = run(real, "fm", m + ["--batch", "--freqs"], stdin=p.stdout)
        assert q.returncode == 0, q.stderr
        for w, pair, line in zip(rates, p.stdout.splitlines(), q.stdout.splitlines()):
            est, sens, status = line.split(",")
            assert status in ("ok", "dead_zone"), (m, w, line)
            if status == "ok":
                # the frequencies carry rounding of a few ulps of their size; the rate error is
                # that divided by the sensitivity d(split)/dW
                hi = max(float(v) for v in pair.split(","))
                tol = 64 * eps * (w + hi / float(sens))
                assert abs(float(est) - w) <= tol, (m, w, line, tol)
        # the single-value form, exactly as a user pastes it
        w = rates[0]
        pair = run(real, "fm", m + ["--rate", repr(w)]).stdout.strip()
        back = run(real, "fm", m + ["--freqs", pair])
        assert back.returncode == 0 and back.stdout.split(",")[2].strip() in ("ok", "dead_zone")


@pytest.mark.parametrize("real", REALS)
def test_tfg_t_column_checked_against_fs(real):
    fs = 1e5
    ok = tfg_csv(n=40, fs=fs)
    assert run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4"], stdin=ok).returncode == 0
    # sampled at 50 kHz, declared as 100 kHz: named line, the implied rate
    slow = tfg_csv(n=40, fs=5e4)
    p = run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4"], stdin=slow)
    assert p.returncode == 3
    assert "<stdin>:3: t = 2.0000000000000002e-05, but --fs 100000 puts sample 1 at 1.0000000000000001e-05" \
        in p.stderr and "implies a sample rate of 50000 Hz" in p.stderr
    # within the documented tolerance (0.01 sample periods): t printed with 7 decimals at
    # 100 kHz rounds by at most 0.005 periods
    rounded = "t,sense\n" + "".join(f"{k / fs:.7f},1\n" for k in range(40))
    assert run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4"], stdin=rounded).returncode == 0
    # one sample 2 % of a period off: rejected by default, accepted with --t-tol 0.05
    rows = [f"{k / fs!r},1" for k in range(40)]
    rows[20] = f"{(20 + 0.02) / fs!r},1"
    jitter = "t,sense\n" + "\n".join(rows) + "\n"
    p = run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4"], stdin=jitter)
    assert p.returncode == 3 and "<stdin>:22:" in p.stderr and "--t-tol 0.01" in p.stderr
    p = run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4", "--t-tol=0.05"], stdin=jitter)
    assert p.returncode == 0, p.stderr
    # a dropped sample (a gap of two periods) is caught
    gap = "t,sense\n" + "".join(f"{k / fs!r},1\n" for k in list(range(10)) + list(range(11, 20)))
    p = run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4"], stdin=gap)
    assert p.returncode == 3 and "<stdin>:12:" in p.stderr
    assert run(real, "tfg-demod", ["--fs", "1e5", "--f0", "1e4", "--t-tol", "0.6"],
               stdin=ok).returncode == 2


def test_can_stream_equals_form_reaches_the_socket():
    """can-stream opens no file; --opt=value is parsed and the interface named in the error."""
    p = run("double", "can-stream", ["--channel=gkno0", "--duration=0.1", "--rate-hz=100"])
    assert p.returncode == 3 and "cannot open gkno0" in p.stderr
    p = run("double", "can-stream", ["--channel", "gkno0", "extra"])
    assert p.returncode == 2 and "unexpected argument: 'extra'" in p.stderr
