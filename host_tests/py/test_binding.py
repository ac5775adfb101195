"""The ctypes binding loads both real-type builds and refuses a mismatch."""

import ctypes

import pytest

from gyrosim import binding


@pytest.mark.parametrize("real", binding.REALS)
def test_loads_matching_real_type(real):
    lib = binding.load(real)
    assert lib.gk_real_name().decode() == real
    assert lib.gk_real_size() == ctypes.sizeof(binding.real_ctype(real))
    assert lib.gk_version().decode() == "0.1.0"


@pytest.mark.parametrize("real", binding.REALS)
def test_status_strings_cross_the_boundary(real):
    assert binding.status_str(0, real) == "ok"
    assert binding.status_str(-2, real).startswith("error")
    assert "unknown" in binding.status_str(-999, real)


def test_mismatched_library_is_rejected(monkeypatch):
    # Point the float loader at the double library: the size check must catch it.
    binding.load.cache_clear()
    monkeypatch.setenv("GYROKIT_LIB_FLOAT", str(binding.library_path("double")))
    try:
        with pytest.raises(RuntimeError, match="expected 4"):
            binding.load("float")
    finally:
        monkeypatch.delenv("GYROKIT_LIB_FLOAT")
        binding.load.cache_clear()


def test_missing_library_is_reported(monkeypatch, tmp_path):
    binding.load.cache_clear()
    monkeypatch.setenv("GYROKIT_LIB", str(tmp_path / "nope.so"))
    try:
        with pytest.raises(binding.LibraryNotBuilt, match="run 'make'"):
            binding.load("double")
    finally:
        monkeypatch.delenv("GYROKIT_LIB")
        binding.load.cache_clear()


@pytest.mark.parametrize("real", binding.REALS)
def test_python_status_codes_match_the_library(real):
    # Every code the binding names is a code the library names, and the first codes beyond
    # both ends are unknown to the library: a code added in C without its Python twin fails here.
    for code, name in binding.STATUS_NAMES.items():
        s = binding.status_str(code, real)
        assert "unknown" not in s, name
        assert s.startswith("ok" if code == 0 else ("warning" if code > 0 else "error")), name
    lo, hi = min(binding.STATUS_NAMES), max(binding.STATUS_NAMES)
    assert "unknown" in binding.status_str(lo - 1, real)
    assert "unknown" in binding.status_str(hi + 1, real)
    assert sorted(binding.STATUS_NAMES) == list(range(lo, hi + 1))
