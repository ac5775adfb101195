"""The validation report opened in a real browser (headless Chromium).

Builds the quick report (``python -m gyrosim report --quick``, a few minutes) unless
build/report/index.html exists and GK_REPORT_REBUILD is not set, opens it in headless
Chromium, saves screenshots under build/report/ (top of the page, a paper table, the noise
figure) and checks, from the summary the page's own script writes into #render-summary after
the load event, that every section rendered without an error, every table has rows, every
image decoded (naturalWidth > 0) and no script error or console error occurred.

Selected only when Chromium is installed AND GK_REPORT_BROWSER=1 (it takes minutes), e.g.
``GK_REPORT_BROWSER=1 .venv/bin/python -m pytest -q host_tests/py/test_report_browser.py``.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
REPORT = ROOT / "build/report/index.html"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = [
    pytest.mark.report,
    pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed"),
    pytest.mark.skipif(os.environ.get("GK_REPORT_BROWSER") != "1",
                       reason="set GK_REPORT_BROWSER=1 to build and check the report (minutes)"),
]

SECTIONS = ["paper-cvg", "paper-tfg", "paper-fm", "accuracy", "noise", "robustness",
            "performance", "provenance"]
TABLES = ["cvg-sec5", "cvg-byN", "tfg-t3", "tfg-t4", "tfg-t5", "fm-t1", "fm-t2", "fm-tpullin",
          "cvg-regime", "tfg-resp", "fm-roundtrip", "noise", "robust", "prov", "timings"]
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--no-first-run", "--hide-scrollbars", "--virtual-time-budget=15000"]


def _chromium(*args: str, timeout: float = 180) -> subprocess.CompletedProcess:
    return subprocess.run([CHROMIUM, *FLAGS, *args], capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def report() -> Path:
    if os.environ.get("GK_REPORT_REBUILD") or not REPORT.exists():
        p = subprocess.run([sys.executable, "-m", "gyrosim", "report", "--quick",
                            "--no-progress"], cwd=ROOT, capture_output=True, text=True,
                           timeout=1200)
        assert REPORT.exists(), f"report not written: {p.stderr[-3000:]}"
    return REPORT


@pytest.fixture(scope="module")
def rendered(report):
    p = _chromium("--enable-logging=stderr", "--v=0", "--dump-dom", report.as_uri())
    assert p.returncode == 0, p.stderr[-2000:]
    m = re.search(r'<pre id="render-summary">(.*?)</pre>', p.stdout, re.S)
    assert m and m.group(1).strip(), "the page's summary script did not run"
    import html

    return json.loads(html.unescape(m.group(1))), p.stderr


def test_every_section_rendered(rendered):
    summary, _ = rendered
    ids = [s["id"] for s in summary["sections"]]
    assert ids == SECTIONS
    bad = [s["id"] for s in summary["sections"] if s["status"] != "ok"]
    assert not bad, f"sections with an error block: {bad}"
    for s in summary["sections"]:
        assert s["tables"] + s["figures"] > 0, f"section {s['id']} is empty"


def test_every_table_has_rows(rendered):
    summary, _ = rendered
    by_id = {t["id"]: t for t in summary["tables"] if t["id"]}
    missing = [t for t in TABLES if t not in by_id]
    assert not missing, f"tables missing: {missing}"
    empty = [t for t in summary["tables"] if t["rows"] == 0 or t["cols"] == 0]
    assert not empty, f"empty tables: {empty}"
    assert by_id["tfg-t3"]["rows"] == 24 and by_id["tfg-t4"]["rows"] == 24
    assert by_id["tfg-t5"]["rows"] == 15


def test_every_image_loaded(rendered):
    summary, _ = rendered
    im = summary["images"]
    # CVG 3, TFG 3, FM 7, regime map, TFG response, FM round trip, Allan
    assert im["total"] >= 17, im
    assert im["loaded"] == im["total"], f"images not decoded: {im['broken']}"


def test_no_script_or_console_errors(rendered):
    summary, log = rendered
    assert summary["errors"] == []
    console = [ln for ln in log.splitlines() if "CONSOLE" in ln and ("rror" in ln or "Uncaught" in ln)]
    assert not console, console


def test_screenshots(report):
    out = report.parent
    shots = {"screenshot-top.png": report.as_uri(),
             "screenshot-table.png": report.as_uri() + "?at=tfg-t3",
             "screenshot-figure.png": report.as_uri() + "?at=noise"}
    for name, url in shots.items():
        path = out / name
        path.unlink(missing_ok=True)
        p = _chromium(f"--screenshot={path}", "--window-size=1400,1000", url)
        assert p.returncode == 0, p.stderr[-2000:]
        data = path.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000, name
