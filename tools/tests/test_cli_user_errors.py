"""Every ``python -m gyrosim`` subcommand rejects bad arguments and unusable files with a clear
message on stderr and a non-zero exit, never with a traceback.

The dispatcher is called in-process (one interpreter, imports once) with the user's argv; an
exception escaping it is exactly what would print a traceback. A subprocess check at the end
confirms the real entry point behaves the same."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from gyrosim.__main__ import main
from gyrosim.commands import COMMANDS

ROOT = Path(__file__).resolve().parents[2]
BAD_DIR = "/proc/nonexistent/dir"  # can never be created

# (argv, what the message must mention); each fails before any long computation
CASES = [
    (["no-such-command"], "unknown command"),
    (["cvg-plots", "--N", "0"], "--N"),
    (["cvg-plots", "--N", "abc"], "--N"),
    (["cvg-plots", "--out", BAD_DIR], "does not exist"),
    (["cvg-regime-map", "--budget", "-1"], "--budget"),
    (["cvg-regime-map", "--budget", "nan"], "--budget"),
    (["cvg-table", "--N", "0"], "--N"),
    (["cvg-table", "--N", "5,x"], "--N"),
    (["cvg-table", "--points", "1"], "--points"),
    (["demo", "--duration", "-1"], "--duration"),
    (["demo", "--duration", "nan"], "--duration"),
    (["fm-beam-plots", "--points", "0"], "--points"),
    (["fm-e2e", "--periods", "10"], "--periods"),
    (["fm-e2e", "--amp-lo", "nan"], "--amp-lo"),
    (["fm-nl-check", "--periods", "1"], "--periods"),
    (["fm-beam-plots", "--outdir", BAD_DIR, "--points", "3"], "/proc/nonexistent"),
    (["fm-config", "--n", "5"], "--n"),
    (["fm-config", "--alpha4", "2"], "alpha4"),
    (["fm-config", "--vdc1", "nan"], "vdc1"),
    (["fm-config", "--area", "-1"], "--area"),
    (["fm-config", "--json", BAD_DIR + "/x.json"], "/proc/nonexistent"),
    (["fm-plots", "--real", "quad"], "--real"),
    (["fm-table", "3"], "invalid choice"),
    (["listen", "--file", "/nonexistent/x.log"], "/nonexistent/x.log"),
    (["listen", "--file", "/etc/hostname"], "cannot read"),
    (["listen", "--duration", "-1", "--interface", "virtual", "--channel", "x"], "--duration"),
    (["listen", "--count", "-5", "--interface", "virtual", "--channel", "x"], "--count"),
    (["listen", "--interface", "bogus", "--channel", "x", "--duration", "1"], "bogus"),
    (["stream", "--model", "tfg", "--rate-hz", "0", "--interface", "virtual", "--channel", "x"], "--rate-hz"),
    (["stream", "--model", "tfg", "--duration", "nan", "--interface", "virtual", "--channel", "x"], "--duration"),
    (["stream", "--model", "bogus"], "invalid choice"),
    (["stream", "--model", "tfg", "--interface", "bogus", "--channel", "x", "--duration", "0.1", "--fast"], "bogus"),
    (["stream", "--model", "tfg", "--interface", "virtual", "--channel", "x", "--duration", "0.1",
      "--fast", "--log", BAD_DIR + "/x.log"], "/proc/nonexistent"),
    (["report", "--jobs", "0"], "--jobs"),
    (["report", "--only", "bogus"], "bogus"),
    (["tfg-plots", "--points", "1"], "--points"),
    (["tfg-table", "9"], "table"),
    (["tfg-table", "3", "--b-drive", "nan"], "coupling"),
    (["stream", "--model", "tfg", "--status-hz", "1e-300", "--interface", "virtual",
      "--channel", "x"], "--status-hz"),
    (["stream", "--model", "tfg", "--status-hz", "nan", "--interface", "virtual",
      "--channel", "x"], "--status-hz"),
    (["listen", "--idle-timeout", "inf", "--interface", "virtual", "--channel", "x"],
     "--idle-timeout"),
    (["listen", "--interval", "nan", "--interface", "virtual", "--channel", "x"], "--interval"),
    (["listen", "--file", "/tmp"], "cannot read"),
    (["demo", "--interval", "0"], "--interval"),
    (["demo", "--consumer-delay", "5"], "--consumer-delay"),
    (["demo", "--duration", "1", "--log", BAD_DIR + "/x.log"], "/proc/nonexistent"),
    (["cvg-table", "--no-progress", "--N", "0"], "--N"),
    (["cvg-plots", "--no-progress", "--N", "0"], "--N"),
    (["cvg-regime-map", "--no-progress", "--budget", "0"], "--budget"),
    (["tfg-table", "9", "--no-progress"], "table"),
    (["tfg-plots", "--no-progress", "--points", "1"], "--points"),
    (["fm-table", "3", "--no-progress"], "invalid choice"),
    (["fm-beam-plots", "--no-progress", "--points", "0"], "--points"),
    (["fm-plots", "--no-progress", "--real", "quad"], "--real"),
    (["stream", "--no-progress", "--model", "tfg", "--rate-hz", "0"], "--rate-hz"),
]

# unreadable log files of every format python-can reads: (name, bytes)
JUNK_LOGS = [
    ("junk.blf", bytes(range(256)) * 2),
    ("empty.blf", b""),
    ("junk.csv", b"\xf6\xff\x00garbage\n"),
    ("junk.log", b"garbage line\n"),
    ("junk.asc", b"\x00\x01\x02\xff\xfe"),
    ("noext", b"(0.0) can0 123#00\n"),
]


def run(argv: list[str], capsys) -> tuple[int, str]:
    try:
        rc = main(list(argv))
    except SystemExit as exc:  # argparse usage errors
        rc = exc.code if isinstance(exc.code, int) else 1
    return rc, capsys.readouterr().err


@pytest.mark.parametrize("argv,mention", CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_arguments_rejected_cleanly(argv, mention, capsys):
    rc, err = run(argv, capsys)
    assert rc != 0, f"accepted: {argv}"
    assert "Traceback" not in err
    # the message proper is one line naming the command (argparse prints usage lines above
    # its one-line "error:" message); it mentions the offending argument or path
    msg = [ln for ln in err.splitlines() if ln.strip() and "VirtualBus" not in ln]
    assert msg, "no message on stderr"
    last = msg[-1]
    assert "gyrosim" in last and mention in last, last


def test_every_command_is_covered():
    covered = {c[0][0] for c in CASES}
    missing = sorted(set(COMMANDS) - covered - {"info"})  # info takes no arguments but --help
    assert not missing, f"no bad-argument case for: {missing}"


def test_info_rejects_unknown_option(capsys):
    rc, err = run(["info", "--bogus"], capsys)
    assert rc == 2 and "Traceback" not in err and "unrecognized arguments" in err


def test_real_entry_point_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "gyrosim", "fm-config", "--json",
                           BAD_DIR + "/x.json"], cwd=ROOT / "tools", capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


@pytest.mark.parametrize("name,data", JUNK_LOGS, ids=[j[0] for j in JUNK_LOGS])
def test_unreadable_log_is_one_line_exit_2(name, data, tmp_path):
    f = tmp_path / name
    f.write_bytes(data)
    p = subprocess.run([sys.executable, "-m", "gyrosim", "listen", "--file", str(f), "--strict"],
                       cwd=ROOT / "tools", capture_output=True, text=True, timeout=120)
    rc, err = p.returncode, p.stderr
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    # either unreadable (exit 2, the file named) or read without a single gyrokit frame
    # (--strict: exit 1, said so)
    if rc == 2:
        assert len(lines) == 1 and lines[0].startswith("gyrosim listen:") and str(f) in lines[0]
    else:
        assert rc == 1 and "no gyrokit frame seen" in lines[-1], err


def test_strict_listen_fails_without_gyrokit_frames(tmp_path):
    # a subprocess: the listener's summary writes to the process's stdout
    f = tmp_path / "foreign.log"
    f.write_text("(1.000000) can0 7FF#0011223344556677\n(1.001000) can0 18FEF100#00\n")
    args = [sys.executable, "-m", "gyrosim", "listen", "--file", str(f)]
    p = subprocess.run(args + ["--strict"], cwd=ROOT / "tools", capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 1
    assert "gyrosim listen: --strict: no gyrokit frame seen (2 frames" in p.stderr
    p = subprocess.run(args, cwd=ROOT / "tools", capture_output=True, text=True, timeout=120)
    assert p.returncode == 0  # without --strict a log of foreign frames is not an error


def test_one_program_name_in_every_help(capsys):
    for name in sorted(COMMANDS):
        try:
            rc = main([name, "--help"])
        except SystemExit as exc:
            rc = exc.code
        out = capsys.readouterr().out
        assert rc == 0, name
        assert out.startswith(f"usage: gyrosim {name}"), (name, out[:80])
        assert "python -m gyrosim" not in out, name
    rc = main(["--help"])
    out = capsys.readouterr().out
    assert rc == 0 and out.startswith("usage: gyrosim ") and "python -m" not in out


LONG = ["cvg-table", "cvg-plots", "cvg-regime-map", "tfg-table", "tfg-plots", "fm-plots",
        "fm-table", "fm-beam-plots", "report", "stream"]


def test_long_commands_have_a_progress_switch(capsys):
    for name in LONG:
        try:
            main([name, "--help"])
        except SystemExit:
            pass
        assert "--no-progress" in capsys.readouterr().out, name


def test_progress_bar_on_stderr_and_off_with_the_flag():
    env = {k: v for k, v in __import__("os").environ.items() if k != "GYROSIM_NO_PROGRESS"}
    args = [sys.executable, "-m", "gyrosim", "cvg-table", "--N", "5,10", "--points", "201"]
    on = subprocess.run(args, cwd=ROOT / "tools", capture_output=True, text=True, timeout=300,
                        env=env)
    off = subprocess.run(args + ["--no-progress"], cwd=ROOT / "tools", capture_output=True,
                         text=True, timeout=300, env=env)
    assert on.returncode == 0 and off.returncode == 0, on.stderr + off.stderr
    assert "cvg-table" in on.stderr and "eps" in on.stderr  # tqdm: "cvg-table: ...eps/s"
    assert off.stderr == ""
    assert on.stdout == off.stdout  # progress never touches the data on stdout


def test_console_script_is_installed():
    exe = Path(sys.executable).with_name("gyrosim")
    if not exe.exists():
        pytest.skip("gyrosim console script not installed in this environment")
    p = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.startswith("usage: gyrosim ")
    p = subprocess.run([str(exe), "stream", "--model", "tfg", "--status-hz", "1e-300",
                        "--interface", "virtual", "--channel", "x"], capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines()[-1].startswith("gyrosim stream: --status-hz")
