"""Progress bars of the long-running gyrosim commands: tqdm on stderr (stdout stays data).

Every command that can run for more than about 2 s shows one; ``--no-progress`` (or the
environment variable ``GYROSIM_NO_PROGRESS=1``) turns them off, e.g. in tests and logs."""

from __future__ import annotations

import argparse
import os
import sys

_enabled = True


def add_flag(ap: argparse.ArgumentParser) -> None:
    """Give a command's parser the ``--no-progress`` flag."""
    ap.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def configure(args: argparse.Namespace) -> None:
    """Apply ``--no-progress`` (and GYROSIM_NO_PROGRESS) for the running command."""
    global _enabled
    _enabled = not getattr(args, "no_progress", False) and \
        os.environ.get("GYROSIM_NO_PROGRESS", "") not in ("1", "yes", "true")


def enabled() -> bool:
    return _enabled


def bar(iterable=None, total: int | None = None, desc: str = "", unit: str = "it"):
    """A tqdm bar on stderr (a no-op bar when progress is off)."""
    from tqdm import tqdm

    tty = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
    return tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr,
                disable=not _enabled, leave=False, dynamic_ncols=True,
                mininterval=0.1 if tty else 2.0)
