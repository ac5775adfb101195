"""``gyrosim <command> [options]`` (also ``python -m gyrosim``) - dispatch to the registered
subcommands."""

from __future__ import annotations

import importlib
import sys

from gyrosim.commands import COMMANDS
from gyrosim.errors import UserError


def _usage(stream) -> None:
    print("usage: gyrosim [--help] <command> [options]\n", file=stream)
    print("gyrokit's reference harness: models, simulators, CAN bridge, plots.\n", file=stream)
    print("commands:", file=stream)
    for name in sorted(COMMANDS):
        print(f"  {name:<18} {COMMANDS[name][1]}", file=stream)
    print("\n'gyrosim <command> --help' describes a command. Commands that run longer than a\n"
          "few seconds show a progress bar on stderr (--no-progress turns it off).", file=stream)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        _usage(sys.stderr)
        return 2
    if argv[0] in ("-h", "--help"):
        _usage(sys.stdout)
        return 0
    name = argv[0]
    if name not in COMMANDS:
        print(f"gyrosim: unknown command '{name}' (try 'gyrosim --help')", file=sys.stderr)
        return 2
    mod_name, _, func = COMMANDS[name][0].partition(":")
    entry = getattr(importlib.import_module(mod_name), func or "main")
    try:
        return int(entry(argv[1:]) or 0)
    except UserError as exc:
        print(f"gyrosim {name}: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        # a file or folder named by the user cannot be read or written: a user error
        where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"gyrosim {name}: {exc.strerror or exc}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"gyrosim {name}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
