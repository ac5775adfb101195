"""Paths of the built artefacts, for the C-vs-reference and CLI tests."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLI = {"double": ROOT / "build/bin/gyrokit", "float": ROOT / "build/float/bin/gyrokit"}
