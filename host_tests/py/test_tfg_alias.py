"""The TFG demodulator's alias rule (gk_tfg_demod_alias_check, gk_tfg_demod_init) against an
independent numpy computation of the folding attenuation.

Reference: the designed response written out from its definition (boxcar of D samples at fs,
Butterworth of order N by the bilinear transform at fs/D with the droop-compensated corner),
sampled densely over the two mixing-product bands f0 +- B and 2 f0 +- B; the figure is the
smallest attenuation among the samples whose alias at fs/D lies in [0, cutoff]."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gyrosim import binding

REALS = ["double", "float"]


def ref_alias_db(fs, f0, fc, D, N, bw=None, npts=400001):
    bw = fc if bw is None else bw
    fout = fs / D
    # droop-compensated corner: |B(fc)|^2 / (1 + (tan(pi fc/fout)/g)^(2N)) = 1/2
    b = 1.0 if D == 1 else abs(math.sin(math.pi * fc * D / fs) / (D * math.sin(math.pi * fc / fs)))
    g = math.tan(math.pi * fc / fout) * (2 * b * b - 1) ** (-1.0 / (2 * N))
    worst = -np.inf
    for c in (f0, 2 * f0):
        f = np.linspace(c - bw, c + bw, npts)
        alias = np.abs(f - np.round(f / fout) * fout)
        m = alias <= fc
        if not m.any():
            continue
        f, alias = f[m], alias[m]
        with np.errstate(divide="ignore", invalid="ignore"):
            box = np.abs(np.sin(np.pi * f * D / fs) / (D * np.sin(np.pi * f / fs))) if D > 1 else np.ones_like(f)
        w = np.tan(np.pi * alias / fout) / g
        mag = box / np.sqrt(1 + w ** (2 * N))
        worst = max(worst, float(np.nanmax(mag)))
    if worst <= 0 or not np.isfinite(worst):
        return 300.0
    return min(300.0, -20 * math.log10(worst))


def c_alias(real, fs, f0, fc, D, N, bw=0.0, floor=None):
    ffi, lib = binding.load(real)
    cfg = ffi.new("gk_tfg_demod_config *")
    assert lib.gk_tfg_demod_config_default(cfg) == lib.GK_OK
    cfg.fs_hz, cfg.f0_hz, cfg.cutoff_hz, cfg.decim, cfg.order = fs, f0, fc, D, N
    cfg.input_bw_hz = bw
    if floor is not None:
        cfg.alias_floor_db = floor
    out = ffi.new("gk_real *")
    st = lib.gk_tfg_demod_alias_check(cfg, out)
    inst = ffi.new("gk_tfg_demod *")
    st_init = lib.gk_tfg_demod_init(inst, cfg)
    assert st == st_init, "the query and init must agree"
    return st, float(out[0]), lib


# (fs, f0, cutoff, D, order, input bandwidth (0: = cutoff))
CASES = [
    (200e3, 10e3, 100.0, 20, 4, 0.0),   # the firmware design: two whole periods per output
    (200e3, 10e3, 100.0, 10, 4, 0.0),   # one output per half period: image on a null
    (200e3, 10e3, 100.0, 40, 4, 0.0),
    (200e3, 10e3, 100.0, 4, 4, 0.0),    # nothing folds into the passband
    (50e3, 4e3, 100.0, 50, 4, 0.0),     # 1 kHz output: f0 band folds, too little boxcar
    (50e3, 4e3, 50.0, 50, 4, 0.0),
    (200e3, 10e3, 100.0, 20, 4, 300.0), # wider sense band: edges nearer the folding point
    (1e6, 10e3, 100.0, 100, 4, 0.0),
    (200e3, 10e3, 100.0, 20, 2, 0.0),
    (200e3, 9.7e3, 100.0, 20, 4, 0.0),  # off the whole-period design
    (48e3, 1e3, 100.0, 8, 4, 0.0),
    (200e3, 10e3, 100.0, 25, 4, 0.0),   # 8 kHz output, 10 kHz and 20 kHz fold to 2 and 4 kHz
    (200e3, 9.7e3, 100.0, 20, 4, 400.0),  # a wide sense band reaches the folding point
    (48e3, 150.0, 100.0, 1, 4, 0.0),    # f0 product band reaches the passband directly
    (200e3, 66e3, 100.0, 3, 4, 0.0),    # image 2 f0 near fs: folds next to DC
]


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("case", CASES, ids=lambda c: "fs%g_f0%g_fc%g_D%d_N%d_bw%g" % c)
def test_alias_figure_matches_numpy(real, case):
    fs, f0, fc, D, N, bw = case
    st, got, lib = c_alias(real, fs, f0, fc, D, N, bw)
    want = ref_alias_db(fs, f0, fc, D, N, bw if bw else None)
    tol = 0.02 if real == "double" else 0.05
    assert got == pytest.approx(want, abs=tol), (got, want)
    assert (st == lib.GK_OK) == (want >= 40.0 + tol) or abs(want - 40.0) < tol


@pytest.mark.parametrize("real", REALS)
def test_firmware_design_accepted_and_refusals(real):
    st, db, lib = c_alias(real, 200e3, 10e3, 100.0, 20, 4)
    assert st == lib.GK_OK and 40.0 < db < 60.0
    st, db, lib = c_alias(real, 50e3, 4e3, 100.0, 50, 4)
    assert st == lib.GK_E_CONFIG and db < 40.0
    # the floor is a configuration field: lowering it accepts the same design
    st2, db2, _ = c_alias(real, 50e3, 4e3, 100.0, 50, 4, floor=db - 0.5)
    assert st2 == lib.GK_OK and db2 == db
    # a refusal for another rule: figure NaN when it cannot be computed
    st, db, lib = c_alias(real, 200e3, 150e3, 100.0, 20, 4)
    assert st == lib.GK_E_CONFIG and math.isnan(db)
    # nothing folds into the passband: the cap
    st, db, lib = c_alias(real, 200e3, 10e3, 100.0, 4, 4)
    assert st == lib.GK_OK and db == 300.0


@pytest.mark.parametrize("real", REALS)
def test_table_path_and_codes_through_binding(real):
    """The binding's table path and integer calls: the same outputs as the NCO path on the
    scaled codes (to the float floor), clipped codes counted."""
    from gyrosim.tfg.c import CDemod

    fs, f0, D = 200e3, 10e3, 20
    t = np.arange(20000) / fs
    codes = np.rint(12000 * np.cos(2 * np.pi * (f0 + 30) * t + 0.2) + 5).astype(np.int16)
    codes[100:103] = 32767
    dt = CDemod(fs, f0, 0.0, 100.0, 4, D, 1.0, real, table=True).ok()
    dn = CDemod(fs, f0, 0.0, 100.0, 4, D, 1.0, real).ok()
    assert dt.path() == "table" and dn.path() == "nco"
    st, r, q, used, nclip = dt.process_codes(codes, 1 / 12000, 5.0)
    assert used == codes.size and nclip == 3
    r2, q2 = dn.process((codes.astype(np.float64) - 5.0) / 12000)
    tol = 2e-4 if real == "float" else 1e-9
    assert np.max(np.abs(r - r2)) < tol and np.max(np.abs(q - q2)) < tol
