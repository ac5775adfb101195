"""ctypes loader of the gyrokit C library (libgyrokit.so).

``load("double")`` opens ``build/lib/libgyrokit.so``, ``load("float")`` opens
``build/float/lib/libgyrokit.so``, both relative to the project root (the folder that holds
``tools/``). The environment variable ``GYROKIT_LIB`` overrides the path of the double build and
``GYROKIT_LIB_FLOAT`` that of the float build. The loaded library's real type is checked against
the request (``gk_real_size``), so a float/double mix-up fails loudly instead of returning
garbage. Each module's prototypes live in its own ``cbind_<module>.py``.
"""

from __future__ import annotations

import ctypes
import os
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
REALS = ("double", "float")

# gk_status codes, as in include/gyrokit/gk_common.h (test_binding checks them against the
# library's gk_status_str, so a renumbering in C cannot go unnoticed here).
GK_OK = 0
GK_W_DEAD_ZONE = 1
GK_W_SATURATED = 2
GK_W_NOT_SETTLED = 3
GK_W_INACCURATE = 4
GK_E_NULL = -1
GK_E_INVALID = -2
GK_E_RANGE = -3
GK_E_CONFIG = -4
GK_E_NOT_INIT = -5
GK_E_NUMERIC = -6
GK_E_OVERFLOW = -7
GK_E_NO_SOLUTION = -8
GK_E_CRITICAL = -9
GK_E_DLC = -10
GK_E_CRC = -11
GK_E_COUNTER = -12
GK_E_ID = -13
GK_E_BUFFER = -14
GK_E_FAILED = -15
STATUS_NAMES = {v: k for k, v in list(globals().items()) if k.startswith(('GK_OK', 'GK_E_', 'GK_W_'))}


class LibraryNotBuilt(RuntimeError):
    """The shared library for the requested real type does not exist (run make)."""


def library_path(real: str = "double") -> Path:
    if real not in REALS:
        raise ValueError(f"real must be one of {REALS}, not {real!r}")
    env = os.environ.get("GYROKIT_LIB" if real == "double" else "GYROKIT_LIB_FLOAT")
    if env:
        return Path(env)
    sub = "build/lib" if real == "double" else "build/float/lib"
    return ROOT / sub / "libgyrokit.so"


def real_ctype(real: str = "double"):
    """The ctypes type of gk_real for the given build."""
    if real not in REALS:
        raise ValueError(f"real must be one of {REALS}, not {real!r}")
    return ctypes.c_double if real == "double" else ctypes.c_float


def real_epsilon(real: str = "double") -> float:
    return 2.220446049250313e-16 if real == "double" else 1.1920929e-07


@lru_cache(maxsize=None)
def load(real: str = "double") -> ctypes.CDLL:
    """Open (once) and return the C library of the given real type."""
    path = library_path(real)
    if not path.exists():
        raise LibraryNotBuilt(f"{path} not found: run 'make' (and 'make GK_REAL=float')")
    lib = ctypes.CDLL(str(path))
    lib.gk_status_str.restype = ctypes.c_char_p
    lib.gk_status_str.argtypes = [ctypes.c_int]
    lib.gk_version.restype = ctypes.c_char_p
    lib.gk_version.argtypes = []
    lib.gk_real_name.restype = ctypes.c_char_p
    lib.gk_real_name.argtypes = []
    lib.gk_real_size.restype = ctypes.c_int
    lib.gk_real_size.argtypes = []
    want = ctypes.sizeof(real_ctype(real))
    if lib.gk_real_size() != want:
        raise RuntimeError(
            f"{path} was built with gk_real of {lib.gk_real_size()} bytes, expected {want} ({real})"
        )
    return lib


def status_str(code: int, real: str = "double") -> str:
    return load(real).gk_status_str(int(code)).decode()


def available(real: str = "double") -> bool:
    return library_path(real).exists()
