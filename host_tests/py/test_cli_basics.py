"""The host CLI's common behaviour: help, version, exit codes."""

import subprocess

import pytest

from gkpaths import CLI


def run(real, *args):
    return subprocess.run([str(CLI[real]), *args], capture_output=True, text=True, timeout=30)


@pytest.mark.parametrize("real", ["double", "float"])
def test_version_names_real_type(real):
    p = run(real, "--version")
    assert p.returncode == 0
    assert p.stdout.strip() == f"gyrokit 0.1.0 (real type {real})"


def test_help_lists_commands():
    p = run("double", "--help")
    assert p.returncode == 0
    assert "usage: gyrokit" in p.stdout and "version" in p.stdout


def test_no_arguments_is_usage_error():
    p = run("double")
    assert p.returncode == 2 and "usage" in p.stderr


def test_unknown_command_is_usage_error():
    p = run("double", "frobnicate")
    assert p.returncode == 2
    assert "unknown command 'frobnicate'" in p.stderr
    assert p.stdout == ""
