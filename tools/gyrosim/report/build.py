"""``gyrosim report [--quick]``: the validation report, one self-contained web page.

Every number on the page comes from a run made while the page is built: the harness's own
subcommands (``gyrosim cvg-table`` ...), the C command-line tool ``build/bin/gyrokit``
(and ``build/float/bin/gyrokit``), the benchmark scripts ``host_tests/bench/*.py``, the
Cortex-M reports (``make size``, ``make stack``, ``make target-bench``, when the cross toolchain
is installed), a short libFuzzer run and the adversarial Unity tests. Nothing is imported from
the harness's model or binding modules: the page depends only on those commands and their
printed output, so it checks them as a user would run them.

Writes ``build/report/index.html`` (images embedded as data: URIs). Progress on stderr.
``--quick``: the same sections at reduced resolution (a few minutes on two cores).
"""

from __future__ import annotations

import argparse
import base64
import concurrent.futures
import csv
import datetime
import html
import importlib.metadata
import io
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gyrosim.errors import UserError
from gyrosim.report import analysis

HERE = Path(__file__).resolve().parent


def _default_root() -> Path:
    cwd = Path.cwd()
    if (cwd / "Makefile").is_file() and (cwd / "lib").is_dir():
        return cwd
    return HERE.parents[2]


# ---------------------------------------------------------------------------------------------
# runs


@dataclass
class Run:
    cmd: list[str]
    rc: int
    out: str
    err: str
    secs: float

    @property
    def ok(self) -> bool:
        return self.rc == 0

    def shell(self) -> str:
        return " ".join(_quote(c) for c in self.cmd)


def _quote(s: str) -> str:
    return s if re.fullmatch(r"[\w@%+=:,./-]+", s) else "'" + s.replace("'", "'\\''") + "'"


@dataclass
class Ctx:
    root: Path
    quick: bool
    work: Path
    runs: list = field(default_factory=list)
    progress: object = None

    @property
    def py(self) -> str:
        return sys.executable

    def cli(self, real: str = "double") -> Path:
        return self.root / ("build/bin/gyrokit" if real == "double" else "build/float/bin/gyrokit")

    def run(self, cmd: list, timeout: float = 900, input: str | None = None,
            env: dict | None = None) -> Run:
        cmd = [str(c) for c in cmd]
        if self.progress:
            self.progress(" ".join(cmd[:4])[:70])
        t0 = time.monotonic()
        e = dict(os.environ)
        e.setdefault("MPLBACKEND", "Agg")
        if env:
            e.update(env)
        try:
            p = subprocess.run(cmd, cwd=self.root, capture_output=True, text=True,
                               timeout=timeout, input=input, env=e)
            r = Run(cmd, p.returncode, p.stdout, p.stderr, time.monotonic() - t0)
        except subprocess.TimeoutExpired as exc:
            out = exc.stdout.decode(errors="replace") if isinstance(exc.stdout, bytes) else (exc.stdout or "")
            r = Run(cmd, -9, out, f"timed out after {timeout:.0f} s", time.monotonic() - t0)
        except OSError as exc:
            r = Run(cmd, -1, "", str(exc), time.monotonic() - t0)
        self.runs.append(r)
        return r

    def gyrosim(self, *args, timeout: float = 900) -> Run:
        return self.run([self.py, "-m", "gyrosim", *args], timeout=timeout)


class StepFailed(Exception):
    def __init__(self, run: Run, what: str = ""):
        super().__init__(what or run.shell())
        self.run_ = run


def need(r: Run, what: str = "") -> Run:
    if not r.ok:
        raise StepFailed(r, what)
    return r


# ---------------------------------------------------------------------------------------------
# page blocks (rendered by templates/index.html.j2)


def table(caption: str, columns: list[str], rows: list[list], note: str = "", cls: str = "",
          tid: str = "") -> dict:
    """rows: lists of cells; a cell is a str/number or a dict(text=..., cls=..., details=...)."""
    def cell(c):
        if isinstance(c, dict):
            return c
        return {"text": _fmt(c)}
    return {"kind": "table", "caption": caption, "columns": columns,
            "rows": [[cell(c) for c in r] for r in rows], "note": note, "cls": cls, "id": tid}


def figure(path: Path, caption: str) -> dict:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return {"kind": "figure", "src": f"data:image/png;base64,{data}", "caption": caption,
            "name": Path(path).name}


def pre(title: str, text: str, open_: bool = False) -> dict:
    return {"kind": "pre", "title": title, "text": text, "open": open_}


def para(text: str) -> dict:
    return {"kind": "para", "text": text}


def account(title: str, text: str, aid: str = "") -> dict:
    return {"kind": "account", "title": title, "text": text, "id": aid}


def error_block(what: str, text: str) -> dict:
    return {"kind": "error", "title": what, "text": text}


def skipped(why: str) -> dict:
    return {"kind": "skipped", "text": why}


def _fmt(v) -> str:
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if v != 0.0 and (abs(v) < 1e-3 or abs(v) >= 1e6):
            return f"{v:.4g}"
        return f"{v:.6g}"
    return str(v)


def run_block(r: Run) -> dict:
    text = f"$ {r.shell()}\n(exit {r.rc}, {r.secs:.1f} s)\n" + r.out
    if r.err.strip():
        text += "\n--- stderr (tail) ---\n" + _strip_progress(r.err)[-3000:]
    return pre(f"raw output: {r.shell()[:90]}", text)


def _strip_progress(s: str) -> str:
    return "\n".join(line.split("\r")[-1] for line in s.splitlines())


# ---------------------------------------------------------------------------------------------
# docs: the accounts (explanations) one click away


def doc_section(root: Path, doc: str, heading: str) -> str:
    """Text of the Markdown section of tools/docs/<doc> whose heading line contains `heading`,
    up to the next heading of the same or a higher level. '' when not found."""
    p = root / "tools/docs" / doc
    try:
        lines = p.read_text().splitlines()
    except OSError:
        return ""
    start, level = None, 0
    fence = False
    for i, line in enumerate(lines):
        if line.startswith("```"):
            fence = not fence
        if fence:
            continue
        m = re.match(r"(#+)\s+(.*)", line)
        if not m:
            continue
        if start is None:
            if heading.lower() in m.group(2).lower():
                start, level = i, len(m.group(1))
        elif len(m.group(1)) <= level:
            return "\n".join(lines[start:i]).strip() + f"\n\n(tools/docs/{doc})"
    if start is None:
        return ""
    return "\n".join(lines[start:]).strip() + f"\n\n(tools/docs/{doc})"


def numbered_items(text: str) -> dict[int, str]:
    """'1. ...' items of a Markdown list (continuation lines indented)."""
    items: dict[int, str] = {}
    cur = None
    for line in text.splitlines():
        m = re.match(r"(\d+)\. (.*)", line)
        if m:
            cur = int(m.group(1))
            items[cur] = m.group(2)
        elif cur is not None and line.startswith("   "):
            items[cur] += " " + line.strip()
        elif cur is not None and line.strip() == "":
            cur = None
    return items


def verdict_cell(ok: bool, reason: str) -> dict:
    if ok:
        return {"text": "reproduced", "cls": "ok"}
    return {"text": "explained", "cls": "expl",
            "details": reason or "See the account below the table."}


# ---------------------------------------------------------------------------------------------
# CSV helpers


def csv_rows(text: str) -> list[list[str]]:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    return list(csv.reader(lines))


def paper_table(text: str, tol_abs: float, tol_rel: float, reason_of, key_cols=1,
                unit: str = ""):
    """Rows of a 'key...,paper,ours,diff' CSV -> table rows with a verdict; also counts."""
    rows, n_rep = [], 0
    recs = csv_rows(text)
    for rec in recs[1:]:
        if len(rec) < key_cols + 2:
            continue
        keys = rec[:key_cols]
        paper, ours = float(rec[key_cols]), float(rec[key_cols + 1])
        diff = ours - paper
        ok = abs(diff) <= tol_abs or (paper != 0.0 and abs(diff) <= tol_rel * abs(paper))
        n_rep += ok
        rows.append(keys + [paper, ours, diff, verdict_cell(ok, "" if ok else reason_of(keys))])
    return rows, n_rep


def tol_note(tol_abs, tol_rel, unit):
    parts = []
    if tol_abs:
        parts.append(f"|diff| <= {tol_abs:g}{unit}")
    if tol_rel:
        parts.append(f"|diff| <= {100 * tol_rel:g} % of the paper's value")
    return "reproduced: " + " or ".join(parts) + "; otherwise the account (click 'explained')."


def figures_from(paths: list[Path], captions: dict[str, str]) -> list[dict]:
    out = []
    for p in paths:
        if p.suffix == ".png" and p.is_file():
            out.append(figure(p, captions.get(p.name, p.name)))
    return out


def printed_pngs(r: Run) -> list[Path]:
    out = []
    for line in r.out.splitlines():
        s = line.strip()
        if s.endswith(".png"):
            out.append(Path(s))
    return out


# ---------------------------------------------------------------------------------------------
# section: CVG paper


def sec_paper_cvg(ctx: Ctx) -> list[dict]:
    blocks = [para("Basarab & Lunin (2021), ring CVG under a sampled angular rate: the "
                   "Section 5 experiment (W(t) = 1 - exp(-t/2) on [0, 5], N segments), eps = "
                   "relative L2 error of x1 of the stepwise (B0) and piecewise-linear (B1) rate "
                   "models against eq. (1) with the smooth rate.")]
    args = ["cvg-table"] + (["--N", "5,10,20", "--points", "1001"] if ctx.quick else
                            ["--variants"])
    r = need(ctx.gyrosim(*args))
    recs = csv_rows(r.out)
    hdr = recs[0]
    data = {}
    order = None
    paper = None
    for rec in recs[1:]:
        if rec[0] == "order":
            order = rec
        elif rec[0].startswith("paper N=5"):
            paper = rec
        elif re.fullmatch(r"\d+", rec[0]):
            data[int(rec[0])] = rec
        elif rec[0] == "variant":
            break
    acc = doc_section(ctx.root, "cvg.md", "The paper's experiment")
    errata = doc_section(ctx.root, "cvg.md", "Errata of the paper")
    reason_linear = ("The paper's 0.013 for the linear model is about half the exact B1 error "
                     "of the stated experiment; the error-budget variants (raw output below) "
                     "locate the difference. Account: tools/docs/cvg.md section 6.\n\n" + acc)
    rows = []
    if paper and 5 in data:
        col = {h: i for i, h in enumerate(hdr)}
        for model, label in (("step", "stepwise (left value)"), ("linear", "piecewise linear")):
            p = float(paper[col[model]])
            o = float(data[5][col[model]])
            ok = abs(o / p - 1.0) <= 0.05
            rows.append([label, p, o, o - p, f"{o / p:.3f}",
                         verdict_cell(ok, "" if ok else reason_linear)])
    blocks.append(table("Section 5: eps at N = 5", ["model", "paper", "gyrokit", "difference",
                                                    "ratio", "verdict"], rows,
                        "reproduced: within 5 % of the printed value.", tid="cvg-sec5"))
    rows = [[int(k)] + [float(x) for x in v[1:]] for k, v in sorted(data.items())]
    if order:
        rows.append(["order (fit)", ""] + [o for o in order[2:]])
    blocks.append(table("eps by segment count N (gyrokit; the paper prints N = 5 only)",
                        hdr, rows, tid="cvg-byN"))
    if acc:
        blocks.append(account("Account: the paper's experiment (tools/docs/cvg.md)", acc,
                              "acc-cvg"))
    if errata:
        blocks.append(account("Errata of the paper (tools/docs/cvg.md)", errata))
    blocks.append(run_block(r))
    out = ctx.work / "cvg"
    out.mkdir(parents=True, exist_ok=True)
    rp = need(ctx.gyrosim("cvg-plots", "--out", out))
    blocks += figures_from(printed_pngs(rp), {
        "cvg_fig2_rate.png": "Figure 2: the rate and its stepwise / piecewise-linear models (N = 5)",
        "cvg_fig3_x1.png": "Figure 3: x1(t), exact and with the rate models (N = 5)",
        "cvg_convergence.png": "Convergence of eps with N (the paper's N = 5 points marked)"})
    return blocks


# ---------------------------------------------------------------------------------------------
# section: TFG paper


def _tfg_reason(items: dict[int, str], table_n: int, ty: str, cell: str) -> str:
    drive_c, sense_c = ty[0] == "C", ty[1] == "C"
    pick = []
    if table_n == 3:
        if cell.startswith("D"):
            pick = [3] if (drive_c and cell == "DDIM") else ([2] if drive_c else [1] if sense_c else [])
        else:
            pick = [3] if (sense_c and cell == "SDIM") else ([2] if sense_c else [])
    elif table_n == 4:
        if cell.startswith("D"):
            if drive_c:
                pick = [3] if cell == "DDIM" else [2]
            else:
                pick = [4] + ([1] if sense_c else [])
        else:
            pick = [6] if sense_c else [5]
    txt = "\n\n".join(f"{i}. {items[i]}" for i in pick if i in items)
    return txt or "No single-cell account: see the account of the table below."


def sec_paper_tfg(ctx: Ctx) -> list[dict]:
    blocks = [para("Fang et al. (2018), tuning-fork gyroscope under imbalance and vibration: "
                   "Tables 3-5 reproduced by the reference model (fixed from the paper's "
                   "description, no per-cell tuning); rate readings in deg/s for 100 deg/s "
                   "applied, Table 5 in Hz.")]
    acc = doc_section(ctx.root, "tfg.md", "Which cells reproduce")
    items = numbered_items(acc)
    caps = {3: "Table 3 (imbalance, no vibration), deg/s",
            4: "Table 4 (imbalance and vibration on the imbalance axis), deg/s",
            5: "Table 5 (in-phase sense resonance of CC types), Hz"}
    for n in (3, 4, 5):
        r = need(ctx.gyrosim("tfg-table", str(n)))
        if n == 5:
            tol_a, tol_r, unit = 0.0, 1e-3, " Hz"
            reason = (lambda keys: "The paper's imbalanced rows follow the first-order formula "
                      "sqrt((1 + SIR)/2) f(SIR = 1) (0.1 Hz from it); the exact eigenvalue of "
                      "eq. (15) differs from it by up to 6.6 Hz. See tools/docs/tfg.md "
                      "section 3, Table 5.")
        else:
            tol_a, tol_r, unit = 2.0, 0.0, " deg/s"
            reason = (lambda keys, n=n: _tfg_reason(items, n, keys[0], keys[1]))
        rows, n_rep = paper_table(r.out, tol_a, tol_r, reason, key_cols=2)
        blocks.append(table(f"{caps[n]}: {n_rep} of {len(rows)} reproduced",
                            ["type", "cell", "paper", "gyrokit", "difference", "verdict"], rows,
                            tol_note(tol_a, tol_r, unit), tid=f"tfg-t{n}"))
        blocks.append(run_block(r))
    if acc:
        blocks.append(account("Account: which cells reproduce, and why the others do not "
                              "(tools/docs/tfg.md)", acc, "acc-tfg"))
    if not ctx.quick:
        r = ctx.gyrosim("tfg-table", "lin")
        if r.ok:
            recs = csv_rows(r.out)
            blocks.append(table("Capacitance linearisation: vibration-induced rate error "
                                "without / with the inverse of eqs. A1-A2, deg/s", recs[0],
                                recs[1:], tid="tfg-lin"))
        blocks.append(run_block(r))
    out = ctx.work / "tfg"
    out.mkdir(parents=True, exist_ok=True)
    rp = need(ctx.gyrosim("tfg-plots", "--outdir", out, "--points", "9" if ctx.quick else "41"))
    blocks += figures_from(printed_pngs(rp), {
        "tfg_fig5_traces.png": "Figure 5: output traces (imbalance, nonlinear sensing)",
        "tfg_fig6_drive_sweeps.png": "Figure 6: drive-axis vibration sweeps",
        "tfg_fig7_sweeps.png": "Figure 7: vibration frequency sweeps"})
    blocks.append(pre("tfg-plots printout (Figure 7c values)", rp.out))
    return blocks


# ---------------------------------------------------------------------------------------------
# section: FM paper


def sec_paper_fm(ctx: Ctx) -> list[dict]:
    blocks = [para("Zhang et al. (2023), tapered-beam FM gyroscope: Tables 1-2 and the pull-in "
                   "voltages of Figure 5 from the differential-quadrature beam model and its "
                   "reduced-order model; Figures 8-11 and 14 drawn by the harness (reference "
                   "model and the C estimator).")]
    t1 = doc_section(ctx.root, "fm-beam.md", "Table 1 (")
    t2 = doc_section(ctx.root, "fm-beam.md", "Table 2 (")
    f5 = doc_section(ctx.root, "fm-beam.md", "Figure 5 (")
    errata = doc_section(ctx.root, "fm-beam.md", "Errata and ambiguities")
    specs = {
        "1": ("Table 1: natural frequencies of the reduced-order model by fit degree, Hz",
              0.0, 1e-3, " (relative)", t1, ["case", "paper", "gyrokit", "difference", "verdict"]),
        "2": ("Table 2: angular gain factor", 5e-4, 0.0, "", t2,
              ["case", "paper", "gyrokit", "difference", "verdict"]),
        "pullin": ("Figure 5: pull-in voltages (a5 = 0), V", 0.02, 0.0, " V", f5,
                   ["case", "paper", "gyrokit", "difference", "verdict"]),
    }
    for which, (cap, ta, tr, unit, acc, cols) in specs.items():
        r = need(ctx.gyrosim("fm-table", which, "--no-progress"))

        def reason(keys, acc=acc, which=which):
            k = keys[0]
            if "literal" in k:
                return ("Eq. (17) taken literally (as printed) gives ten times the pull-in "
                        "voltage: an erratum of the paper; see the errata below.\n\n" + errata)
            return acc or errata
        rows, n_rep = paper_table(r.out, ta, tr, reason)
        blocks.append(table(f"{cap}: {n_rep} of {len(rows)} reproduced", cols, rows,
                            tol_note(ta, tr, unit.replace(" (relative)", "")),
                            tid=f"fm-t{which}"))
        if acc:
            blocks.append(account(f"Account: {cap.split(':')[0]} (tools/docs/fm-beam.md)", acc))
        blocks.append(run_block(r))
    if errata:
        blocks.append(account("Errata and ambiguities of the paper (tools/docs/fm-beam.md)",
                              errata, "acc-fm"))
    out = ctx.work / "fm"
    out.mkdir(parents=True, exist_ok=True)
    rb = need(ctx.gyrosim("fm-beam-plots", "--outdir", out, "--points",
                          "11" if ctx.quick else "41"))
    rf = need(ctx.gyrosim("fm-plots", "--out", out, "--real", "double"))
    blocks += figures_from(printed_pngs(rb) + printed_pngs(rf), {
        "fm-beam-pullin.png": "Figure 5: pull-in voltage against the taper",
        "fm-beam-fig8-split.png": "Figure 8: frequency split against the rate",
        "fm-beam-convergence.png": "DQM convergence of the natural frequencies",
        "fm_fig9.png": "Figure 9 (reference model and the C estimator, double)",
        "fm_fig10.png": "Figure 10 (reference model and the C estimator, double)",
        "fm_fig11.png": "Figure 11 (reference model and the C estimator, double)",
        "fm_fig14.png": "Figure 14 (reference model and the C estimator, double)"})
    return blocks


# ---------------------------------------------------------------------------------------------
# section: accuracy


def _markdown_table(text: str):
    lines = [ln for ln in text.splitlines() if ln.startswith("|")]
    if len(lines) < 3:
        return None
    split = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines]
    return split[0], [r for r in split[2:]]


def _hold_cell(txt: str) -> dict:
    m = re.match(r"(\d+)/(\d+) hold", txt)
    if m:
        cls = "ok" if m.group(1) == m.group(2) else "warn"
        return {"text": txt, "cls": cls}
    return {"text": txt}


def _tfg_response(ctx: Ctx, real: str, fs: float, f0: float, decim: int, cutoff: float,
                  order: int, freqs: list[int]) -> np.ndarray:
    fout = fs / decim
    settle, window = 0.3, 1.0
    n = int(round((settle + window) * fs))
    t = np.arange(n) / fs
    amp = 0.5 / len(freqs)
    x = np.zeros(n)
    for f in freqs:
        x += amp * np.cos(2 * np.pi * (f0 + f) * t)
    buf = io.StringIO()
    buf.write("t,sense\n")
    np.savetxt(buf, np.column_stack([t, x]), fmt="%.17g", delimiter=",")
    r = need(ctx.run([ctx.cli(real), "tfg-demod", "--fs", repr(fs), "--f0", repr(f0),
                      "--decim", str(decim), "--cutoff", repr(cutoff), "--order", str(order)],
                     input=buf.getvalue(), timeout=300))
    y = np.loadtxt(io.StringIO(r.out), delimiter=",", skiprows=1)
    z = y[:, 1] + 1j * y[:, 2]
    k0 = int(round(settle * fout))
    z = z[k0:k0 + int(round(window * fout))]
    return analysis.tone_amplitudes(z, fout, freqs) / amp


def _subplots(nrows: int = 1, ncols: int = 1, figsize=(6.4, 4)):
    """Figure and axes without pyplot (sections run in threads; pyplot is not thread-safe)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols)
    return fig, axes


def _fm_coef(ctx: Ctx) -> tuple[dict, list[str]]:
    r = need(ctx.gyrosim("fm-config", "--cli-args"))
    args = r.out.split()
    coef = {args[i][2:]: float(args[i + 1]) for i in range(0, len(args) - 1, 2)}
    return coef, args


def sec_accuracy(ctx: Ctx) -> list[dict]:
    blocks = [para("The C library (double and float builds) against the harness's independent "
                   "references and oracles.")]
    # --- CVG regime map
    png = ctx.work / "cvg_regime_map.png"
    args = ["cvg-regime-map", "--png", png] + (["--quick", "--budget", "60"] if ctx.quick else
                                               ["--budget", "300"])
    r = ctx.gyrosim(*args, timeout=1200)
    blocks.append({"kind": "h3", "text": "CVG: segment transition matrices against mpmath "
                                         "(regime map)"})
    if r.ok:
        mt = _markdown_table(r.out)
        if mt:
            hdr, rows = mt
            rows = [r_[:3] + [_hold_cell(c) for c in r_[3:]] for r_ in rows]
            tail = [ln for ln in r.out.splitlines() if "cells evaluated" in ln]
            blocks.append(table("Per regime and sign of the rate slope c: cells where the "
                                "method holds (error <= 1e-12 double, 1e-5 float) and the worst "
                                "error", hdr, rows, " ".join(tail), cls="small",
                                tid="cvg-regime"))
        if png.is_file():
            blocks.append(figure(png, "Regime map: log10 error of each method per cell "
                                      "(C double and C float in the last rows)"))
    else:
        blocks.append(error_block("cvg-regime-map failed", r.err[-3000:]))
    blocks.append(run_block(r))
    # --- TFG demodulator response vs design
    blocks.append({"kind": "h3", "text": "TFG demodulator: magnitude response against the "
                                         "design"})
    fs, f0, decim, cutoff, order = 200e3, 10e3, 4, 100.0, 4
    freqs = [2, 5, 10, 20, 40, 60, 80, 100, 120, 150, 200, 300, 500] if ctx.quick else \
        [1, 2, 3, 5, 7, 10, 15, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 140, 160, 200,
         250, 300, 400, 500, 700, 1000]
    design = analysis.design_response(np.array(freqs, float), fs, decim, cutoff, order)
    meas = {}
    for real in ("double", "float"):
        if ctx.cli(real).exists():
            meas[real] = _tfg_response(ctx, real, fs, f0, decim, cutoff, order, freqs)
    rows = []
    for i, f in enumerate(freqs):
        row = [f, 20 * math.log10(design[i])]
        for real in ("double", "float"):
            if real in meas:
                m = meas[real][i]
                row += [20 * math.log10(m), abs(m - design[i])]
        rows.append(row)
    cols = ["offset from f0 (Hz)", "design |H| (dB)"]
    for real in meas:
        cols += [f"C {real} |H| (dB)", f"C {real} |error| (abs)"]
    worst = {real: float(np.max(np.abs(meas[real] - design))) for real in meas}
    blocks.append(table(
        f"Tone at f0 + f through gyrokit tfg-demod (fs = {fs:g} Hz, f0 = {f0:g} Hz, D = {decim}, "
        f"order {order}, cutoff {cutoff:g} Hz); worst |error|: "
        + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()), cols, rows,
        "Design: boxcar |B(f)| times the pre-warped bilinear Butterworth with the corner "
        "raised for |H(cutoff)| = 1/sqrt(2) (tools/docs/tfg-demod.md section 2), evaluated "
        "here in numpy. Measured: all tones in one record, each projected onto its own "
        "frequency in rate + i quad (the 2 f0 image falls on the other sign).", tid="tfg-resp"))
    ff = np.logspace(0, math.log10(fs / decim / 2 * 0.99), 400)
    fig, ax = _subplots(figsize=(6.4, 4))
    ax.semilogx(ff, 20 * np.log10(analysis.design_response(ff, fs, decim, cutoff, order)),
                "k-", lw=1, label="design")
    for real, mk in (("double", "o"), ("float", "x")):
        if real in meas:
            ax.semilogx(freqs, 20 * np.log10(meas[real]), mk, label=f"C {real}")
    ax.set_ylim(-80, 3)
    ax.set_xlabel("f (Hz, offset from f0)")
    ax.set_ylabel("|H| (dB)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    p = ctx.work / "tfg_response.png"
    fig.savefig(p, dpi=100)
    blocks.append(figure(p, "TFG demodulator response: design and the C builds"))
    # --- FM round trips
    blocks.append({"kind": "h3", "text": "FM estimator: round trips and the forward model"})
    coef, args = _fm_coef(ctx)
    wc_guess = coef["omega1"] / math.sqrt(max(coef["c1"] * coef["c3"], 1e-9)) / 10
    rates = np.logspace(-3, math.log10(wc_guess), 30 if ctx.quick else 200)
    rows = []
    fig, ax = _subplots(figsize=(6.4, 4))
    ref = np.array([analysis.fm_natural_freqs(w, *(coef[k] for k in (
        "omega1", "omega2", "c1", "c2", "c3", "c4"))) for w in rates])
    for real in ("double", "float"):
        exe = ctx.cli(real)
        if not exe.exists():
            continue
        rf = need(ctx.run([exe, "fm", *args, "--rate", "--batch"],
                          input="".join(f"{float(w):.17g}\n" for w in rates)))
        fr = np.array([[float(v) for v in ln.split(",")[:2]] for ln in rf.out.split()])
        rb = need(ctx.run([exe, "fm", *args, "--freqs", "--batch"],
                          input="".join(f"{float(a):.17g},{float(b):.17g}\n" for a, b in fr)))
        est = []
        stat = []
        for ln in rb.out.split():
            parts = ln.split(",")
            est.append(float(parts[0]))
            stat.append(parts[2] if len(parts) > 2 else "")
        est = np.array(est)
        rel = np.abs(est - rates) / rates
        fwd = np.max(np.abs(fr - ref) / ref)
        okn = sum(1 for s in stat if s == "ok")
        eps = 2.0 ** (-52 if real == "double" else -23)
        floor = 2.0 * eps * max(coef["omega1"], coef["omega2"]) / (
            math.sqrt(coef["c1"] * coef["c3"]) * rates)
        rows.append([real, len(rates), okn, f"{rates[0]:.3g}..{rates[-1]:.3g}",
                     float(np.max(rel)), float(np.median(rel)), float(np.max(rel / floor)),
                     float(fwd)])
        ax.loglog(rates, np.maximum(rel, 1e-18), ".-", label=f"C {real}")
    ax.set_xlabel("rate W (rad/s)")
    ax.set_ylabel("|W_est - W| / W")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    p = ctx.work / "fm_roundtrip.png"
    fig.savefig(p, dpi=100)
    blocks.append(table("Rate -> natural frequencies (gyrokit fm --rate) -> rate (gyrokit fm "
                        "--freqs), the tapered-beam reduced-order model of fm-config",
                        ["build", "rates", "status ok", "range (rad/s)", "max rel. error",
                         "median rel. error", "max error / rounding floor",
                         "forward vs numpy model (max rel.)"], rows,
                        "Rounding floor: frequencies rounded to the real type carry eps w0 each, "
                        "so any inverse has |dW|/W ~ 2 eps w0 / (sqrt(c1 c3) W) "
                        "(tools/docs/fm.md section 3); a ratio of order 1 is the best possible. "
                        "The forward check compares the C natural frequencies with the "
                        "quadratic in w^2 solved in numpy (gyrosim.report.analysis).",
                        tid="fm-roundtrip"))
    blocks.append(figure(p, "FM round-trip relative error against the rate"))
    for real in ("double", "float"):
        rr = ctx.gyrosim("fm-plots", "--report", "--real", real)
        blocks.append(pre(f"gyrosim fm-plots --report --real {real} (C vs mpmath "
                          f"and the paper's errata figures)", rr.out + (
                              "" if rr.ok else "\n" + rr.err[-2000:]), open_=(real == "double")))
    return blocks


# ---------------------------------------------------------------------------------------------
# section: noise


def _fit_wn_bi(taus, adev, tmin, tmax):
    sel = (taus >= tmin) & (taus <= tmax)
    t, s2 = taus[sel], adev[sel] ** 2
    A = np.column_stack([1.0 / t, np.ones_like(t)]) / s2[:, None]
    sol, *_ = np.linalg.lstsq(A, np.ones_like(t), rcond=None)
    n2, f2 = max(sol[0], 0.0), max(sol[1], 0.0)
    return math.sqrt(n2), math.sqrt(f2) / analysis.FLICKER_FLOOR


def _noise_rows(name, taus, adev, rec_len, N_pred, B_pred, fit_range):
    ro = analysis.read_off(taus, adev)
    n_fit, b_fit = _fit_wn_bi(taus, adev, *fit_range)
    # 1-sigma statistical uncertainty of an Allan deviation at tau from a record of length T:
    # about 1/sqrt(2 (T/tau - 1)) (T/tau independent averages); read at tau = 1 s for the ARW
    # and at the minimum for the bias instability
    def unc(tau):
        return 1.0 / math.sqrt(2.0 * max(rec_len / tau - 1.0, 1.0))
    u_arw = unc(1.0)
    u_bi = unc(float(taus[int(np.argmin(adev))]))

    def verdict(fit, pred, u):
        dev = fit / pred - 1.0
        ok = abs(dev) <= 3.0 * u
        return {"text": f"{100 * dev:+.1f} % ({'consistent' if ok else 'outside'} 3 sigma)",
                "cls": "ok" if ok else "warn"}
    # deg/s/sqrt(Hz) -> deg/sqrt(h): x 60; deg/s -> deg/h: x 3600
    return [
        [name, "ARW (deg/sqrt(h))", N_pred * 60, ro["arw"] * 60, n_fit * 60,
         f"{100 * u_arw:.1f} %", verdict(n_fit, N_pred, u_arw)],
        [name, "bias instability (deg/h)", B_pred * 3600, ro["bi"] * 3600, b_fit * 3600,
         f"{100 * u_bi:.1f} %", verdict(b_fit, B_pred, u_bi)],
    ]


def sec_noise(ctx: Ctx) -> list[dict]:
    rng = np.random.default_rng(20261217)
    blocks = [para(
        "Simulated sensors with white and flicker-like noise injected on the angular rate "
        "(plus white pick-off or frequency-measurement noise), read through the C command-line "
        "tool; Allan deviation of the rate output (allantools.oadev). Predictions from the "
        "injected noise, IEEE 952 conventions: white rate noise of standard deviation s per "
        "sample at rate fs has ARW N = s/sqrt(fs); flicker rate noise of two-sided PSD "
        "B^2/(2 pi f) gives the Allan floor 0.664 B (B = bias instability). 'read off': "
        "ARW from the -1/2 slope line at tau = 1 s, BI = minimum / 0.664; 'fitted': least "
        "squares of sigma^2 = N^2/tau + (0.664 B)^2 over the tau range shown.")]
    dur = 120.0 if ctx.quick else 600.0
    rows = []
    curves = []
    # --- TFG: sense = (Omega/S) cos + q sin + e, demodulated
    fs, f0, decim, cutoff, order, S = 5e3, 500.0, 2, 100.0, 4, 100.0
    fout = fs / decim
    N_r, B, N_e = 0.004, 0.01, 0.003           # deg/s/sqrt(Hz), deg/s, deg/s/sqrt(Hz)
    sig_e = N_e * math.sqrt(fs / 2.0) / S        # N_e^2 = 2 S^2 sig_e^2 / fs
    n = int(dur * fs)
    t = np.arange(n) / fs
    omega = 10.0 + analysis.rate_noise(n, fs, N_r, B, 200.0, rng)
    th = 2 * np.pi * np.mod(t * f0, 1.0)
    x = omega / S * np.cos(th) + 0.05 * np.sin(th) + sig_e * rng.standard_normal(n)
    buf = io.StringIO()
    buf.write("t,sense\n")
    np.savetxt(buf, np.column_stack([t, x]), fmt="%.9g", delimiter=",")
    text = buf.getvalue()
    del buf
    N_tfg = math.hypot(N_r, N_e)
    for real in ("double", "float"):
        exe = ctx.cli(real)
        if not exe.exists():
            continue
        r = need(ctx.run([exe, "tfg-demod", "--fs", repr(fs), "--f0", repr(f0), "--decim",
                          str(decim), "--cutoff", repr(cutoff), "--order", str(order),
                          "--scale", repr(S)], input=text, timeout=900))
        y = np.loadtxt(io.StringIO(r.out), delimiter=",", skiprows=1, usecols=1)
        y = y[int(0.5 * fout):]
        taus, ad, ae = analysis.allan(y, fout)
        curves.append((f"TFG demodulator, C {real}", taus, ad, N_tfg, B))
        rows += _noise_rows(f"TFG demod, C {real}", taus, ad, len(y) / fout, N_tfg, B, (0.02, taus[-1]))
    del text
    # --- FM: rate -> natural frequencies (numpy model) + frequency noise -> gyrokit fm --freqs
    coef, args = _fm_coef(ctx)
    fe = 200.0
    W0 = 1.0                                     # rad/s
    d2r = math.pi / 180.0
    m = int(dur * fe)
    N_rf, B_f, N_ff = 0.004, 0.01, 0.003         # deg/s/sqrt(Hz), deg/s, deg/s/sqrt(Hz)
    slope = abs(analysis.fm_split_slope(W0, coef))
    # split noise sqrt(2) sig_f per sample -> rate sqrt(2) sig_f / slope (rad/s)
    sig_f = N_ff * d2r * math.sqrt(fe) * slope / math.sqrt(2.0)
    w = W0 + d2r * (N_rf * math.sqrt(fe) * rng.standard_normal(m)
                    + analysis.flicker(m, fe, B_f, rng))
    cargs = [coef[k] for k in ("omega1", "omega2", "c1", "c2", "c3", "c4")]
    lohi = np.array([analysis.fm_natural_freqs(float(v), *cargs) for v in w])
    lohi += sig_f * rng.standard_normal(lohi.shape)
    inp = "".join(f"{float(a):.17g},{float(b):.17g}\n" for a, b in lohi)
    for real in ("double", "float"):
        exe = ctx.cli(real)
        if not exe.exists():
            continue
        N_pred = math.hypot(N_rf, N_ff)
        note = ""
        q = 2.0 ** (math.floor(math.log2(max(coef["omega1"], coef["omega2"]))) - 23)
        # the common-mode consistency test must admit the injected frequency noise
        tol = 6.0 * sig_f + (q if real == "float" else 0.0)
        r = need(ctx.run([exe, "fm", *args, "--freq-tol", f"{tol:.6g}", "--freqs", "--batch"],
                         input=inp, timeout=900))
        est = np.array([float(ln.split(",")[0]) for ln in r.out.split()]) / d2r
        if real == "float":
            # inputs rounded to binary32: uniform error of one ulp width per frequency
            N_q = math.sqrt(2.0 * q * q / 12.0) / slope / d2r / math.sqrt(fe)
            N_pred = math.sqrt(N_pred ** 2 + N_q ** 2)
            note = " (+ input rounding)"
        taus, ad, ae = analysis.allan(est, fe)
        curves.append((f"FM estimator, C {real}", taus, ad, N_pred, B_f))
        rows += _noise_rows(f"FM estimator, C {real}{note}", taus, ad, len(est) / fe, N_pred, B_f,
                            (taus[0], taus[-1]))
    blocks.append(table(f"Angle random walk and bias instability, {dur:g} s records",
                        ["channel", "figure", "predicted", "read off", "fitted",
                         "stat. uncertainty (1 sigma)", "fitted vs predicted"], rows,
                        f"TFG: fs = {fs:g} Hz, f0 = {f0:g} Hz, D = {decim}, order {order}, "
                        f"cutoff {cutoff:g} Hz, scale {S:g} deg/s per unit; rate noise (band-limited to "
                        f"200 Hz) N = {N_r} deg/s/sqrt(Hz), pick-off noise {sig_e:.3g} rms (ARW {N_e}: "
                        f"N_e^2 = 2 S^2 s_e^2/fs after mixing with 2 cos), B = {B} deg/s. FM: "
                        f"estimates at {fe:g} Hz, W = {W0} rad/s, rate noise N = {N_rf}, "
                        f"frequency noise {sig_f:.3g} rad/s rms on each frequency (ARW {N_ff} "
                        f"through d split/dW = {slope:.4g}), B = {B_f} deg/s; float: plus the "
                        "rounding of the frequencies to binary32 (q^2/12 per frequency). In float the "
                        f"frequency step at {coef['omega1']:.0f} rad/s (q = {2.0 ** (math.floor(math.log2(max(coef['omega1'], coef['omega2']))) - 23):.3g} "
                        "rad/s) exceeds the injected frequency noise, so the float estimate's error "
                        "is quantisation that follows the slowly varying rate, not white noise: "
                        "its Allan curve sits above the white-noise model (a resolution limit of "
                        "binary32 frequencies at this carrier, not of the estimator's algebra).",
                        tid="noise"))
    fig, axes = _subplots(1, 2, figsize=(11, 4.2))
    for ax, key in zip(axes, ("TFG", "FM")):
        for name, taus, ad, Np, Bp in curves:
            if name.startswith(key):
                ax.loglog(taus, ad, ".-", label=name)
                ax.loglog(taus, analysis.predicted_adev(taus, Np, Bp), "--", lw=0.8,
                          label=f"predicted ({name.split()[-1]})")
        ax.set_xlabel("tau (s)")
        ax.set_ylabel("Allan deviation (deg/s)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        ax.set_title("TFG demodulator rate" if key == "TFG" else "FM estimator rate")
    fig.tight_layout()
    p = ctx.work / "allan.png"
    fig.savefig(p, dpi=100)
    blocks.append(figure(p, "Allan deviation of the rate outputs and the noise model"))
    return blocks


# ---------------------------------------------------------------------------------------------
# section: performance


_HEADLINES = [
    (r"median over h\*omega.*?B0 (\d+), B1 (\d+)", "CVG B0 / B1 instructions per segment "
     "(median, typical h*omega)", lambda m: f"{m.group(1)} / {m.group(2)}"),
    (r"^\s*(gk_fm_\w+)\s+([\d.]+) instr", None, None),
    (r"D =\s+10:\s+([\d.]+) instructions/sample", "TFG demod instructions per input sample "
     "(float, D = 10)", lambda m: m.group(1)),
    (r"C float .*?samples/s\s+ratio\s+([\d.]+)x", "TFG demod throughput vs numpy+scipy "
     "(float)", lambda m: m.group(1) + "x"),
    (r"pack\s+: .*?ratio ([\d.]+)", "frame pack: cantools + Python CRC time / C codec time",
     lambda m: m.group(1)),
]


def _headlines(name: str, text: str) -> list[list]:
    out = []
    real = None
    for line in text.splitlines():
        m = re.search(r"(double|float) build, instructions per call", line)
        if m:
            real = m.group(1)
        for pat, label, fmt in _HEADLINES:
            mm = re.search(pat, line)
            if not mm:
                continue
            if label is None:
                out.append([name, f"{mm.group(1)} instructions per call ({real})", mm.group(2)])
            else:
                out.append([name, label, fmt(mm)])
    return out


def sec_performance(ctx: Ctx) -> list[dict]:
    blocks = [para("Host figures from the benchmark scripts, run now, each printing gyrokit and "
                   "its peer side by side (instruction counts by callgrind; wall-clock ratios "
                   "on this machine, which is shared and loaded, so ratios rather than absolute "
                   "times); Cortex-M figures from the cross reports when the toolchain is "
                   "installed.")]
    heads = []
    benches = sorted((ctx.root / "host_tests/bench").glob("*.py"))
    raws = []
    for b in benches:
        r = ctx.run([ctx.py, b], timeout=1800)
        heads += _headlines(b.name, r.out)
        raws.append((b, r))
    if heads:
        blocks.append(table("Headline figures (parsed from the printouts below)",
                            ["script", "figure", "value"], heads, tid="perf-head"))
    for b, r in raws:
        title = f"{b.relative_to(ctx.root)} (exit {r.rc}, {r.secs:.0f} s)"
        text = r.out + ("" if r.ok else "\n--- stderr ---\n" + _strip_progress(r.err)[-3000:])
        blocks.append(pre(title, text, open_=True))
        if not r.ok:
            blocks.append(error_block(f"{b.name} failed (exit {r.rc})", r.err[-1500:]))
    blocks.append({"kind": "h3", "text": "Cortex-M (arm-none-eabi-gcc, qemu-system-arm)"})
    if shutil.which("arm-none-eabi-gcc") is None:
        blocks.append(skipped("arm-none-eabi-gcc not installed: no Cortex-M figures."))
        return blocks
    targets = ["size", "stack"] + (["target-bench"] if shutil.which("qemu-system-arm") else [])
    for tgt in targets:
        r = ctx.run(["make", "--no-print-directory", tgt], timeout=1800)
        text = r.out + ("" if r.ok else "\n--- stderr ---\n" + r.err[-3000:])
        blocks.append(pre(f"make {tgt} (exit {r.rc}, {r.secs:.0f} s)", text, open_=True))
        if not r.ok:
            blocks.append(error_block(f"make {tgt} failed (exit {r.rc})", r.err[-1500:]))
    if "target-bench" not in targets:
        blocks.append(skipped("qemu-system-arm not installed: no Cortex-M instruction counts."))
    return blocks


# ---------------------------------------------------------------------------------------------
# section: robustness


def _parse_fuzz(text: str) -> list[list]:
    rows = []
    for line in text.splitlines():
        p = line.split()
        if len(p) == 8 and p[-1] in ("ok", "FAILED") and p[1].isdigit():
            rows.append(p[:7] + [{"text": p[7], "cls": "ok" if p[7] == "ok" else "bad"}])
    return rows


def sec_robustness(ctx: Ctx) -> list[dict]:
    blocks = [para("A short libFuzzer run made now (clang, ASan + UBSan, seed 1, the committed "
                   "seed corpora) and the adversarial Unity tests (status matrices over the "
                   "documented input classes) of both real types.")]
    blocks.append({"kind": "h3", "text": "Fuzzing"})
    if shutil.which("clang") is None:
        blocks.append(skipped("clang not installed: no fuzz run."))
    else:
        srcs = sorted((ctx.root / "host_tests/fuzz").glob("fuzz_*.c"))
        names = [s.stem for s in srcs]
        if ctx.quick:
            names = [n for n in names if n in ("fuzz_frame", "fuzz_fm", "fuzz_cvg")] or names[:2]
        bins = [f"build/fuzz/{n}" for n in names]
        rb = ctx.run(["make", "--no-print-directory", "-j2", *bins], timeout=1800)
        if not rb.ok:
            blocks.append(error_block("building the fuzz targets failed", rb.err[-3000:]))
        else:
            secs = 3 if ctx.quick else 10
            r = ctx.run([ctx.py, "host_tests/fuzz/run_fuzz.py", "--seconds", str(secs), "--runs",
                         "1000000000", "--seed", "1", *bins], timeout=len(bins) * (secs + 150))
            rows = _parse_fuzz(r.out)
            last = r.out.strip().splitlines()[-1] if r.out.strip() else ""
            if rows:
                blocks.append(table(f"{len(rows)} targets, {secs} s each: {last}",
                                    ["target", "execs", "seconds", "execs/s", "cov", "ft",
                                     "corpus", "result"], rows,
                                    "" if not ctx.quick else
                                    "Quick mode: three targets; the full report runs all.",
                                    tid="fuzz"))
            if not r.ok:
                blocks.append(error_block("fuzz run failed", r.out[-3000:] + r.err[-2000:]))
            blocks.append(run_block(r))
    blocks.append({"kind": "h3", "text": "Adversarial Unity tests"})
    rows = []
    for real, d in (("double", "build/tests"), ("float", "build/float/tests")):
        exes = sorted(p for p in (ctx.root / d).glob("test_robust_*") if p.suffix == "")
        for exe in exes:
            r = ctx.run([exe], timeout=600)
            tests = re.findall(r":(test_\w+):(PASS|FAIL|IGNORE)", r.out)
            m = re.search(r"(\d+) Tests (\d+) Failures (\d+) Ignored", r.out)
            summ = m.group(0) if m else f"exit {r.rc}"
            ok = r.ok and m is not None and m.group(2) == "0"
            rows.append([real, exe.name, len(tests),
                         ", ".join(n for n, s in tests)[:400],
                         {"text": summ, "cls": "ok" if ok else "bad"}])
    if rows:
        blocks.append(table("test_robust_* of both builds", ["build", "program", "tests",
                                                            "test functions", "result"], rows,
                            tid="robust"))
    else:
        blocks.append(skipped("test_robust_* not built (make tests)."))
    return blocks


# ---------------------------------------------------------------------------------------------
# section: provenance


def _first_line(cmd: list[str]) -> str:
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
        return (p.stdout or p.stderr).strip().splitlines()[0]
    except (OSError, IndexError, subprocess.TimeoutExpired):
        return "not available"


def provenance(ctx: Ctx, t_start: float, timings: dict) -> list[dict]:
    git = lambda *a: _first_line(["git", "-C", str(ctx.root), *a])  # noqa: E731
    dirty = subprocess.run(["git", "-C", str(ctx.root), "status", "--porcelain"],
                           capture_output=True, text=True).stdout.strip()
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    rows = [
        ["git commit", git("rev-parse", "HEAD")],
        ["git describe / branch", git("describe", "--always", "--dirty") + " / "
         + git("rev-parse", "--abbrev-ref", "HEAD")],
        ["working tree", "clean" if not dirty else f"{len(dirty.splitlines())} changed files"],
        ["commit date", git("log", "-1", "--format=%cI")],
        ["report built", datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")],
        ["mode", "quick" if ctx.quick else "full"],
        ["build time", f"{time.monotonic() - t_start:.0f} s"],
        ["gyrokit (double CLI)", _first_line([str(ctx.cli("double")), "--version"])],
        ["gyrokit (float CLI)", _first_line([str(ctx.cli("float")), "--version"])],
    ]
    for name, cmd in (("gcc", ["gcc", "--version"]), ("clang", ["clang", "--version"]),
                      ("arm-none-eabi-gcc", ["arm-none-eabi-gcc", "--version"]),
                      ("qemu-system-arm", ["qemu-system-arm", "--version"]),
                      ("valgrind", ["valgrind", "--version"]), ("make", ["make", "--version"])):
        rows.append([name, _first_line(cmd) if shutil.which(cmd[0]) else "not installed"])
    rows.append(["python", sys.version.split()[0] + f" ({sys.executable})"])
    for pkg in ("numpy", "scipy", "matplotlib", "mpmath", "jinja2", "MarkupSafe", "allantools",
                "cffi", "cantools", "python-can", "tqdm", "gyrosim"):
        try:
            v = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            v = "not installed"
        rows.append([f"python package {pkg}", v])
    u = platform.uname()
    rows += [["machine", f"{u.system} {u.release} {u.machine}"], ["cpu", cpu],
             ["cores", str(os.cpu_count())]]
    blocks = [table("Provenance", ["item", "value"], rows, tid="prov")]
    blocks.append(table("Section run times", ["section", "seconds", "status"],
                        [[k, f"{v[0]:.1f}", {"text": v[1], "cls": "ok" if v[1] == "ok" else "bad"}]
                         for k, v in timings.items()], tid="timings"))
    runs = "\n".join(f"{r.secs:7.1f} s  exit {r.rc:3d}  {r.shell()[:200]}" for r in ctx.runs)
    blocks.append(pre(f"Every command run for this page ({len(ctx.runs)})", runs))
    return blocks


# ---------------------------------------------------------------------------------------------

SECTIONS = [
    ("paper-cvg", "Paper: CVG ring under a sampled rate (Basarab & Lunin 2021)", sec_paper_cvg),
    ("paper-tfg", "Paper: TFG imbalance and vibration (Fang et al. 2018)", sec_paper_tfg),
    ("paper-fm", "Paper: tapered-beam FM gyroscope (Zhang et al. 2023)", sec_paper_fm),
    ("accuracy", "Accuracy: the C library against references and oracles", sec_accuracy),
    ("noise", "Noise: Allan deviation of the rate outputs", sec_noise),
    ("robustness", "Robustness: fuzzing and adversarial inputs", sec_robustness),
    ("performance", "Performance: host and Cortex-M, with peers", sec_performance),
]


def _nav(sid: str, title: str) -> str:
    if sid.startswith("paper-"):
        return sid.split("-", 1)[1].upper() + " paper"
    return title.split(":")[0]


def render(sections: list[dict], ctx: Ctx, wall: float) -> str:
    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(HERE / "templates")),
                             autoescape=jinja2.select_autoescape(["html", "j2"]),
                             undefined=jinja2.StrictUndefined)
    tpl = env.get_template("index.html.j2")
    return tpl.render(sections=sections, quick=ctx.quick, wall=wall,
                      built=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="gyrosim report", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="same sections at reduced resolution (a few minutes)")
    ap.add_argument("--out", default=None, help="output folder (default build/report)")
    ap.add_argument("--root", default=None, help="source tree (default: the current folder "
                                                  "if it is one, else the package's)")
    ap.add_argument("--only", default="", help="comma-separated section ids to run (debugging): "
                    + ",".join(s[0] for s in SECTIONS))
    ap.add_argument("--jobs", type=int, default=2, help="sections run concurrently (default 2)")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    a = ap.parse_args(argv)
    root = Path(a.root).resolve() if a.root else _default_root()
    if not (root / "Makefile").is_file():
        raise UserError(f"{root} is not a gyrokit source tree")
    out = Path(a.out) if a.out else root / "build/report"
    out.mkdir(parents=True, exist_ok=True)
    only = {s for s in a.only.split(",") if s}
    unknown = only - {s[0] for s in SECTIONS}
    if unknown:
        raise UserError(f"unknown section(s) {', '.join(sorted(unknown))}")
    if a.jobs < 1:
        raise UserError("--jobs must be >= 1")
    missing = [str(p) for p in (root / "build/bin/gyrokit", root / "build/float/bin/gyrokit")
               if not p.exists()]
    if missing:
        print("gyrosim report: missing " + ", ".join(missing) + " (make all; make all "
              "GK_REAL=float): the sections needing them will show an error", file=sys.stderr)
    t0 = time.monotonic()
    from tqdm import tqdm

    chosen = [s for s in SECTIONS if not only or s[0] in only]
    bar = tqdm(total=len(chosen), desc="report", unit="section", file=sys.stderr,
               disable=a.no_progress, dynamic_ncols=True)
    results: dict[str, dict] = {}
    timings: dict[str, tuple[float, str]] = {}
    with tempfile.TemporaryDirectory(prefix="gk-report-") as td:
        def one(sec):
            sid, title, fn = sec
            ctx = Ctx(root, a.quick, Path(td) / sid)
            ctx.work.mkdir(parents=True, exist_ok=True)
            ctx.progress = lambda s: bar.set_postfix_str(f"{sid}: {s}", refresh=True)
            ts = time.monotonic()
            try:
                blocks = fn(ctx)
                status = "ok"
                if any(b["kind"] == "error" for b in blocks):
                    status = "error"
            except StepFailed as exc:
                r = exc.run_
                blocks = [error_block(f"step failed: {r.shell()[:200]} (exit {r.rc})",
                                      r.out[-3000:] + "\n" + _strip_progress(r.err)[-4000:])]
                status = "error"
            except Exception:  # a broken section must not take the page down
                blocks = [error_block("section failed", traceback.format_exc())]
                status = "error"
            secs = time.monotonic() - ts
            bar.update(1)
            bar.write(f"  {sid}: {status} ({secs:.0f} s)", file=sys.stderr)
            return sid, title, blocks, status, secs, ctx

        # performance measures wall-clock ratios: in the full report it runs alone, after the
        # others; the quick one runs it first, beside the others (instruction counts do not
        # depend on the load, the wall-clock ratios are then rougher)
        if a.quick:
            par = sorted(chosen, key=lambda s: s[0] != "performance")
            seq = []
        else:
            par = [s for s in chosen if s[0] != "performance"]
            seq = [s for s in chosen if s[0] == "performance"]
        ctxs = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
            for sid, title, blocks, status, secs, ctx in pool.map(one, par):
                results[sid] = {"id": sid, "title": title, "blocks": blocks, "status": status,
                                "nav": _nav(sid, title)}
                timings[sid] = (secs, status)
                ctxs.append(ctx)
        for s in seq:
            sid, title, blocks, status, secs, ctx = one(s)
            results[sid] = {"id": sid, "title": title, "blocks": blocks, "status": status,
                                "nav": _nav(sid, title)}
            timings[sid] = (secs, status)
            ctxs.append(ctx)
        bar.close()
        allc = Ctx(root, a.quick, Path(td))
        for c in ctxs:
            allc.runs += c.runs
        sections = [results[s[0]] for s in chosen]
        sections.append({"id": "provenance", "title": "Provenance", "status": "ok",
                         "nav": "Provenance",
                         "blocks": provenance(allc, t0, timings)})
        wall = time.monotonic() - t0
        page = render(sections, allc, wall)
    index = out / "index.html"
    index.write_text(page, encoding="utf-8")
    bad = [s["id"] for s in sections if s["status"] != "ok"]
    print(f"wrote {index} ({len(page) / 1e6:.1f} MB, {wall:.0f} s"
          + (f"; sections with errors: {', '.join(bad)}" if bad else "") + ")", file=sys.stderr)
    print(index)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
