"""The examples of the user guides (tools/docs/guide-*.md) compile, link and pass.

Every fenced ```c block whose first line is the comment `/* example: <name> */` is a complete
program. Each is compiled with the installed-header include path only (include/), with
-std=c99 -Wall -Wextra -Werror, linked against the static double library and, with
-DGK_REAL_FLOAT, the static float library, run, and must exit 0. The examples check their own
results against independently known values (closed-form solutions, synthetic inputs) and
return non-zero when a check fails.
"""

import re
import shutil
import subprocess

import pytest

from gkpaths import ROOT

DOCS = ROOT / "tools" / "docs"
GUIDES = sorted(DOCS.glob("guide-*.md"))
# The user guides the docs index promises: one per module.
EXPECTED_GUIDES = {"guide-cvg.md", "guide-tfg.md", "guide-fm.md", "guide-fm-track.md",
                   "guide-frame.md"}
LIBS = {"double": ROOT / "build" / "lib" / "libgyrokit.a",
        "float": ROOT / "build" / "float" / "lib" / "libgyrokit.a"}
DEFINES = {"double": [], "float": ["-DGK_REAL_FLOAT"]}
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O1"]

# ```c, then the marker comment as the block's first line, up to the closing fence.
_BLOCK = re.compile(r"^```c[ \t]*\n(/\* example: ([A-Za-z0-9_.-]+) \*/\n.*?)^```[ \t]*$",
                    re.M | re.S)


def extract(text):
    """(name, source) of every example block of a Markdown text."""
    return [(m.group(2), m.group(1)) for m in _BLOCK.finditer(text)]


def _examples():
    out = []
    for guide in GUIDES:
        for name, src in extract(guide.read_text(encoding="utf-8")):
            out.append((guide.name, name, src))
    return out


EXAMPLES = _examples()
CC = shutil.which("gcc") or shutil.which("cc")


def build_and_run(src, real, workdir, stem):
    """Compile src against the library of the real type, run it; (stage, rc, output)."""
    c_file = workdir / f"{stem}_{real}.c"
    exe = workdir / f"{stem}_{real}"
    c_file.write_text(src, encoding="utf-8")
    cmd = [CC, *CFLAGS, *DEFINES[real], f"-I{ROOT / 'include'}", str(c_file),
           str(LIBS[real]), "-lm", "-o", str(exe)]
    comp = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if comp.returncode != 0:
        return "compile", comp.returncode, " ".join(cmd) + "\n" + comp.stdout + comp.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    return "run", run.returncode, run.stdout + run.stderr


def _need(real):
    if CC is None:
        pytest.skip("no C compiler (gcc/cc) on PATH")
    if not LIBS[real].is_file():
        pytest.skip(f"{LIBS[real].relative_to(ROOT)} not built (make all-dbl all-flt)")


def test_every_guide_has_an_example():
    names = {g.name for g in GUIDES}
    assert EXPECTED_GUIDES <= names, f"missing user guides: {sorted(EXPECTED_GUIDES - names)}"
    per_guide = {g: 0 for g in names}
    for guide, _, _ in EXAMPLES:
        per_guide[guide] += 1
    empty = sorted(g for g, n in per_guide.items() if n == 0)
    assert not empty, f"guides without a '/* example: ... */' block: {empty}"
    labels = [n for _, n, _ in EXAMPLES]
    assert len(labels) == len(set(labels)), f"example names must be unique: {labels}"


def test_extract_finds_only_marked_blocks():
    text = ("```c\nint main(void) { return 1; }\n```\n"
            "```c\n/* example: one */\nint main(void) { return 0; }\n```\n"
            "```python\n/* example: two */\n```\n")
    assert extract(text) == [("one", "/* example: one */\nint main(void) { return 0; }\n")]


@pytest.mark.parametrize("real", ["double", "float"])
def test_runner_detects_a_failing_example(real, tmp_path):
    """Negative control: a program that fails its own check is reported as a failure."""
    _need(real)
    src = ('/* example: negative-control */\n#include "gyrokit/gyrokit.h"\n'
           "int main(void) { return gk_real_size() == (int)sizeof(gk_real) ? 1 : 0; }\n")
    stage, rc, _ = build_and_run(src, real, tmp_path, "negative")
    assert (stage, rc) == ("run", 1)
    stage, rc, _ = build_and_run(src.replace("return gk", "return undeclared_gk"), real,
                                 tmp_path, "negative_cc")
    assert stage == "compile" and rc != 0


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("guide,name,src", EXAMPLES, ids=[f"{g}:{n}" for g, n, _ in EXAMPLES])
def test_guide_example(guide, name, src, real, tmp_path):
    _need(real)
    stage, rc, output = build_and_run(src, real, tmp_path, name.replace(".", "_"))
    assert rc == 0, f"{guide} example '{name}' ({real}) failed at {stage} (exit {rc}):\n{output}"
