"""The one loader of the gyrokit C library, built from the public headers (cffi, ABI mode).

``load("double")`` opens ``build/lib/libgyrokit.so``, ``load("float")`` opens
``build/float/lib/libgyrokit.so`` (relative to the project root; ``GYROKIT_LIB`` and
``GYROKIT_LIB_FLOAT`` override them) and returns ``(ffi, lib)``.

Nothing here or in the per-module bindings writes a struct layout, a prototype, a constant or a
status table by hand: the Makefile preprocesses ``include/gyrokit/gyrokit.h`` with the library's
real type into ``gyrokit.cdef`` beside the shared library (``make`` rebuilds it whenever a header
changes), and cffi parses that. ``ffi.new("gk_cvg *")`` therefore has exactly the C layout, and
``lib.GK_E_RANGE``, ``lib.GK_FRAME_ID_STATUS`` are the header's values.

Each real type has its own FFI object (``gk_real`` differs), opened once and shared by every
module, so bindings cannot disturb each other whatever order they are loaded in.
"""

from __future__ import annotations

import os
import re
from functools import lru_cache
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
REALS = ("double", "float")

_INT_DEFINE = re.compile(r"^#define\s+(GK_\w+)\s+(\(?-?(?:0[xX][0-9a-fA-F]+|\d+)[uUlL]*\)?)\s*$")
_REAL_DEFINE = re.compile(r"^#define\s+(GK_\w+)\s+GK_R\((-?[0-9.eE+-]+)\)\s*$")


class LibraryNotBuilt(RuntimeError):
    """The shared library (or its cdef) for the requested real type does not exist (run make)."""


class GkError(RuntimeError):
    """A C call returned an error status; ``.status`` holds the gk_status code."""

    def __init__(self, status: int, what: str, real: str = "double"):
        self.status = int(status)
        super().__init__(f"{what}: {status_str(status, real)} ({status})")


def _check_real(real: str) -> None:
    if real not in REALS:
        raise ValueError(f"real must be one of {REALS}, not {real!r}")


def library_path(real: str = "double") -> Path:
    _check_real(real)
    env = os.environ.get("GYROKIT_LIB" if real == "double" else "GYROKIT_LIB_FLOAT")
    if env:
        return Path(env)
    sub = "build/lib" if real == "double" else "build/float/lib"
    return ROOT / sub / "libgyrokit.so"


def cdef_path(real: str = "double") -> Path:
    """The preprocessed public headers that describe the library at library_path(real)."""
    return library_path(real).with_name("gyrokit.cdef")


def available(real: str = "double") -> bool:
    return library_path(real).exists() and cdef_path(real).exists()


def _split_cdef(text: str) -> tuple[str, dict[str, float]]:
    """Declarations for cffi (integer GK_ macros kept as #define) and the GK_R(...) constants."""
    keep: list[str] = []
    reals: dict[str, float] = {}
    for line in text.splitlines():
        if line.startswith("#"):
            m = _INT_DEFINE.match(line)
            if m:
                keep.append(f"#define {m.group(1)} {m.group(2).strip('()').rstrip('uUlL')}")
                continue
            m = _REAL_DEFINE.match(line)
            if m:
                reals[m.group(1)] = float(m.group(2))
            continue
        keep.append(line)
    return "\n".join(keep) + "\n", reals


@lru_cache(maxsize=None)
def _open(real: str, lib_path: str | None = None):
    import cffi  # imported here: the reference models never need it

    path = Path(lib_path) if lib_path else library_path(real)
    cdef = path.with_name("gyrokit.cdef")
    if not path.exists() or not cdef.exists():
        what = "" if real == "double" else " GK_REAL=float"
        raise LibraryNotBuilt(f"{path} or {cdef.name} not found: run 'make{what}'")
    decls, reals = _split_cdef(cdef.read_text())
    ffi = cffi.FFI()
    ffi.cdef(decls)
    lib = ffi.dlopen(str(path))
    want = ffi.sizeof("gk_real")
    if lib.gk_real_size() != want or want != (8 if real == "double" else 4):
        raise RuntimeError(f"{path} was built with gk_real of {lib.gk_real_size()} bytes, "
                           f"its headers say {want} ({real} requested)")
    return ffi, lib, reals


def load(real: str = "double", lib_path: str | Path | None = None) -> tuple[Any, Any]:
    """``(ffi, lib)`` of the library of the given real type (opened once). ``lib_path`` opens
    another build (e.g. one made with -DGK_TFG_MAX_ORDER=8); its headers must be preprocessed
    into ``gyrokit.cdef`` beside it, as ``make`` does for the default builds."""
    _check_real(real)
    ffi, lib, _ = _open(real, str(lib_path) if lib_path else None)
    return ffi, lib


def real_constants(real: str = "double") -> dict[str, float]:
    """The public headers' ``#define GK_... GK_R(x)`` constants (e.g. GK_CVG_K_DEFAULT)."""
    _check_real(real)
    return dict(_open(real)[2])


def status_codes(real: str = "double") -> dict[str, int]:
    """Name -> value of every gk_status code, from the header's enum."""
    ffi, _ = load(real)
    return dict(ffi.typeof("gk_status").relements)


def status_name(code: int, real: str = "double") -> str:
    ffi, _ = load(real)
    return ffi.typeof("gk_status").elements.get(int(code), f"status {int(code)}")


def status_str(code: int, real: str = "double") -> str:
    ffi, lib = load(real)
    return ffi.string(lib.gk_status_str(int(code))).decode()


def check(status: int, what: str, real: str = "double", ok_warnings: bool = True) -> int:
    """Raise GkError for an error status (< 0); return the status otherwise."""
    if status < 0 or (status > 0 and not ok_warnings):
        raise GkError(status, what, real)
    return int(status)


def real_epsilon(real: str = "double") -> float:
    _check_real(real)
    return 2.220446049250313e-16 if real == "double" else 1.1920929e-07


def real_dtype(real: str = "double"):
    """The numpy dtype of gk_real for the given build."""
    import numpy as np

    _check_real(real)
    return np.float64 if real == "double" else np.float32


def as_real_array(ffi: Any, real: str, values) -> tuple[Any, Any]:
    """A contiguous numpy array of gk_real and a ``gk_real *`` pointing into it (keep both)."""
    import numpy as np

    arr = np.ascontiguousarray(values, dtype=real_dtype(real))
    return arr, ffi.cast("gk_real *", ffi.from_buffer(arr))

