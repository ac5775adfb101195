#!/usr/bin/env python3
"""Export check: every global symbol a library object defines is public or internal.

    exportcheck.py --nm NM --cdef gyrokit.cdef OBJ...

- a symbol with the gk_ prefix must be declared (function or object) in the public headers;
  the declarations are read from the headers preprocessed for the library's real type
  (gyrokit.cdef, written by the Makefile) and parsed with pycparser;
- gki_ is the prefix of internal functions shared between translation units (lib/*_int.h,
  lib/gk_internal.h): allowed, not declared publicly;
- any other exported name (no gk_/gki_ prefix) is rejected.
Exit 1 with one line per offending symbol (object, name, reason); 0 when clean.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys

from pycparser import c_ast, c_parser

# Types cffi knows without headers; the .cdef is preprocessed against empty system headers.
PRELUDE = """
typedef signed char int8_t; typedef unsigned char uint8_t;
typedef short int16_t; typedef unsigned short uint16_t;
typedef int int32_t; typedef unsigned int uint32_t;
typedef long long int64_t; typedef unsigned long long uint64_t;
typedef unsigned long size_t; typedef long ptrdiff_t; typedef long intptr_t;
typedef unsigned long uintptr_t;
"""


def declared_names(cdef: str) -> set[str]:
    with open(cdef) as f:
        lines = [l for l in f if not l.lstrip().startswith("#")]
    ast = c_parser.CParser().parse(PRELUDE + "".join(lines), filename=cdef)
    names = set()
    for node in ast.ext:
        if isinstance(node, c_ast.Decl) and node.name and "typedef" not in (node.storage or []):
            names.add(node.name)  # function prototypes and extern objects
        elif isinstance(node, c_ast.FuncDef):
            names.add(node.decl.name)  # static inline helpers, if any
    return names


def exported(nm: str, obj: str) -> list[str]:
    out = subprocess.run([nm, "-g", "--defined-only", obj], check=True, capture_output=True,
                         text=True).stdout
    return [p[-1] for p in (l.split() for l in out.splitlines()) if len(p) >= 3]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nm", required=True)
    ap.add_argument("--cdef", required=True, help="preprocessed public headers")
    ap.add_argument("objects", nargs="+")
    args = ap.parse_args(argv)
    public = declared_names(args.cdef)
    gk_public = sorted(n for n in public if n.startswith("gk_"))
    bad = []
    n_sym = 0
    for obj in args.objects:
        for sym in exported(args.nm, obj):
            n_sym += 1
            where = os.path.basename(obj)
            if sym.startswith("gki_"):
                continue
            if sym.startswith("gk_"):
                if sym not in public:
                    bad.append(f"{where}: {sym} is exported with the public prefix but no "
                               "public header declares it (make it static or name it gki_)")
            else:
                bad.append(f"{where}: {sym} is exported without the gk_/gki_ prefix")
    for b in bad:
        print("exportcheck: " + b)
    print(f"exportcheck: {len(args.objects)} objects, {n_sym} exported symbols, "
          f"{len(gk_public)} public gk_ declarations in {os.path.basename(args.cdef)}: "
          + ("clean" if not bad else f"{len(bad)} VIOLATIONS"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
