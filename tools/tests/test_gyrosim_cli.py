"""``python -m gyrosim``: help, dispatch and one-line user errors."""

import subprocess
import sys

from gyrosim.commands import COMMANDS


def run(*args):
    return subprocess.run([sys.executable, "-m", "gyrosim", *args], capture_output=True,
                          text=True, timeout=120)


def test_help_lists_every_registered_command():
    p = run("--help")
    assert p.returncode == 0
    for name in COMMANDS:
        assert name in p.stdout


def test_unknown_command_exits_2_without_traceback():
    p = run("no-such-command")
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_every_command_has_help():
    for name in COMMANDS:
        p = run(name, "--help")
        assert p.returncode == 0, (name, p.stderr)
        assert "Traceback" not in p.stderr
