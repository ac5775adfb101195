"""``gyrosim info``: what is installed and which C libraries the binding finds."""

from __future__ import annotations

import argparse

import gyrosim
from gyrosim import binding


def main(argv: list[str]) -> int:
    argparse.ArgumentParser(prog="gyrosim info", description=__doc__).parse_args(argv)
    print(f"gyrosim {gyrosim.__version__}")
    for real in binding.REALS:
        path = binding.library_path(real)
        if binding.available(real):
            ffi, lib = binding.load(real)
            print(f"{real}: {path} (gyrokit {ffi.string(lib.gk_version()).decode()}, "
                  f"gk_real={ffi.string(lib.gk_real_name()).decode()})")
        else:
            print(f"{real}: {path} (not built)")
    return 0
