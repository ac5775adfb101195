"""``make install`` gives a prefix a firmware build can use: headers, static library, pkg-config."""

import os
import re
import subprocess

import pytest

from gkpaths import ROOT

PROGRAM = r"""
#include <stdio.h>
#include <string.h>
#include "gyrokit/gyrokit.h"
int main(void)
{
    /* The installed header and library must agree on the real type. */
    if (gk_real_size() != (int)sizeof(gk_real)) return 1;
    printf("%s %s\n", gk_version(), gk_real_name());
    return strcmp(gk_status_str(GK_OK), "ok") != 0;
}
"""


def pc_fields(pc_text):
    vars_ = {}
    fields = {}
    for line in pc_text.splitlines():
        m = re.match(r"^(\w+)=(.*)$", line)
        if m:
            vars_[m.group(1)] = m.group(2)
            continue
        m = re.match(r"^(\w[\w.]*): (.*)$", line)
        if m:
            fields[m.group(1)] = m.group(2)

    def expand(s):
        for _ in range(5):
            s = re.sub(r"\$\{(\w+)\}", lambda mm: vars_[mm.group(1)], s)
        return s

    return {k: expand(v) for k, v in fields.items()}


@pytest.mark.parametrize("real", ["double", "float"])
def test_installed_prefix_builds_and_links_a_program(tmp_path, real):
    prefix = tmp_path / "prefix"
    build = tmp_path / "build"
    subprocess.run(["make", "-s", "--no-print-directory", "install", f"PREFIX={prefix}",
                    f"GK_REAL={real}", f"BUILD={build}"], cwd=ROOT, check=True,
                   capture_output=True, timeout=300)
    assert (prefix / "include/gyrokit/gk_common.h").exists()
    assert (prefix / "lib/libgyrokit.a").exists()
    pc = pc_fields((prefix / "lib/pkgconfig/gyrokit.pc").read_text())
    assert pc["Version"] == "0.1.0"
    assert ("-DGK_REAL_FLOAT" in pc["Cflags"]) == (real == "float")
    src = tmp_path / "app.c"
    src.write_text(PROGRAM)
    exe = tmp_path / "app"
    # Exactly what a user types: the flags come from pkg-config alone (no --static, no -lm).
    env = {**os.environ, "PKG_CONFIG_PATH": str(prefix / "lib/pkgconfig")}
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "gyrokit"], env=env, check=True,
                           capture_output=True, text=True, timeout=30).stdout.split()
    cmd = ["cc", "-std=c99", str(src), "-o", str(exe), *flags]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    out = subprocess.run([str(exe)], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0
    assert out.stdout.strip() == f"0.1.0 {real}"
