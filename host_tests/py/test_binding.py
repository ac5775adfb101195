"""The cffi binding: built from the headers, loads both real types, refuses a mismatch."""

import re
from pathlib import Path

import pytest

from gyrosim import binding

HEADER = Path(binding.ROOT) / "include/gyrokit/gk_common.h"


@pytest.mark.parametrize("real", binding.REALS)
def test_loads_matching_real_type(real):
    ffi, lib = binding.load(real)
    assert ffi.string(lib.gk_real_name()).decode() == real
    assert lib.gk_real_size() == ffi.sizeof("gk_real") == (8 if real == "double" else 4)
    assert ffi.string(lib.gk_version()).decode() == \
        re.search(r'#define GK_VERSION_STRING "(.*)"', HEADER.read_text()).group(1)


@pytest.mark.parametrize("real", binding.REALS)
def test_status_strings_cross_the_boundary(real):
    assert binding.status_str(0, real) == "ok"
    assert binding.status_str(-2, real).startswith("error")
    assert "unknown" in binding.status_str(-999, real)


def test_mismatched_library_is_rejected(monkeypatch):
    # Point the float loader at the double library: the header (float) and library disagree.
    binding._open.cache_clear()
    monkeypatch.setenv("GYROKIT_LIB_FLOAT", str(binding.library_path("double")))
    try:
        with pytest.raises(RuntimeError, match="gk_real of 8 bytes"):
            binding.load("float")
    finally:
        monkeypatch.delenv("GYROKIT_LIB_FLOAT")
        binding._open.cache_clear()


def test_missing_library_is_reported(monkeypatch, tmp_path):
    binding._open.cache_clear()
    monkeypatch.setenv("GYROKIT_LIB", str(tmp_path / "nope.so"))
    try:
        with pytest.raises(binding.LibraryNotBuilt, match="run 'make'"):
            binding.load("double")
    finally:
        monkeypatch.delenv("GYROKIT_LIB")
        binding._open.cache_clear()


def _enum_in_header():
    # An independent reading of the header text (not through cffi): NAME = value pairs.
    body = HEADER.read_text().split("typedef enum gk_status {", 1)[1].split("} gk_status;", 1)[0]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"(GK_\w+)\s*=\s*(-?\d+)", body)}


@pytest.mark.parametrize("real", binding.REALS)
def test_status_codes_come_from_the_header(real):
    codes = binding.status_codes(real)
    assert codes == _enum_in_header()
    for name, code in codes.items():
        s = binding.status_str(code, real)
        assert "unknown" not in s, name
        assert s.startswith("ok" if code == 0 else ("warning" if code > 0 else "error")), name
        assert binding.status_name(code, real) == name
    lo, hi = min(codes.values()), max(codes.values())
    assert "unknown" in binding.status_str(lo - 1, real)
    assert "unknown" in binding.status_str(hi + 1, real)
    assert sorted(codes.values()) == list(range(lo, hi + 1))
