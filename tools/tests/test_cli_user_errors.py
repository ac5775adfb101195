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
