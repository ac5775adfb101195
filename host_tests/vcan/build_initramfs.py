#!/usr/bin/env python3
"""Build the guest initramfs for the SocketCAN integration test.

Contents: static busybox, /init (guest_init.sh), and the kernel modules the guest needs
(virtio PCI + 9p to mount the host tree; can-dev, can, can-raw, vcan), taken from the
installed linux-image package that matches the chosen /boot/vmlinuz-*, in dependency order
from its modules.dep (.ko.xz / .ko.zst are decompressed on the host).

usage: build_initramfs.py OUT_DIR   -> OUT_DIR/initramfs.cpio.gz, prints the vmlinuz path
"""

import glob
import gzip
import lzma
import os
import shutil
import subprocess
import sys

WANT = ["virtio_pci", "9pnet_virtio", "9p", "can-dev", "can", "can-raw", "vcan"]


def kernel():
    for vmlinuz in sorted(glob.glob("/boot/vmlinuz-*"), reverse=True):
        ver = vmlinuz.split("vmlinuz-", 1)[1]
        mdir = f"/lib/modules/{ver}"
        if glob.glob(f"{mdir}/kernel/net/can/can.ko*"):
            return vmlinuz, ver, mdir
    sys.exit("no /boot/vmlinuz-* with CAN modules (apt-get install linux-image-amd64)")


def module_order(mdir):
    deps, path_of = {}, {}
    with open(f"{mdir}/modules.dep") as f:
        for line in f:
            mod, rest = line.split(":", 1)
            name = os.path.basename(mod).split(".ko")[0]
            path_of[name] = mod
            deps[mod] = rest.split()
    builtin = set()
    if os.path.exists(f"{mdir}/modules.builtin"):
        with open(f"{mdir}/modules.builtin") as f:
            builtin = {os.path.basename(x.strip()).split(".ko")[0] for x in f}
    order = []

    def visit(mod):
        for d in deps.get(mod, []):
            visit(d)
        if mod not in order:
            order.append(mod)

    for name in WANT:
        if name in path_of:
            visit(path_of[name])
        elif name.replace("-", "_") in builtin or name in builtin:
            continue
        else:
            sys.exit(f"module {name} neither in modules.dep nor built in")
    return order


def main():
    out = os.path.abspath(sys.argv[1])
    vmlinuz, ver, mdir = kernel()
    root = os.path.join(out, "initramfs")
    shutil.rmtree(root, ignore_errors=True)
    for d in ("bin", "mods", "proc", "sys", "dev", "host", "tmp"):
        os.makedirs(os.path.join(root, d))
    busybox = shutil.which("busybox") or "/bin/busybox"
    shutil.copy(busybox, os.path.join(root, "bin/busybox"))
    here = os.path.dirname(os.path.abspath(__file__))
    shutil.copy(os.path.join(here, "guest_init.sh"), os.path.join(root, "init"))
    os.chmod(os.path.join(root, "init"), 0o755)
    names = []
    for mod in module_order(mdir):
        src = os.path.join(mdir, mod)
        base = os.path.basename(mod)
        dst = os.path.join(root, "mods", base.split(".ko")[0] + ".ko")
        if base.endswith(".ko.xz"):
            with lzma.open(src) as fi, open(dst, "wb") as fo:
                shutil.copyfileobj(fi, fo)
        elif base.endswith(".ko.zst"):
            subprocess.run(["zstd", "-d", "-q", "-f", src, "-o", dst], check=True)
        elif base.endswith(".ko.gz"):
            with gzip.open(src) as fi, open(dst, "wb") as fo:
                shutil.copyfileobj(fi, fo)
        else:
            shutil.copy(src, dst)
        names.append(os.path.basename(dst))
    with open(os.path.join(root, "modules.list"), "w") as f:
        f.write("\n".join(names) + "\n")
    cpio = os.path.join(out, "initramfs.cpio.gz")
    files = subprocess.run(["find", "."], cwd=root, capture_output=True, text=True,
                           check=True).stdout
    data = subprocess.run(["busybox", "cpio", "-o", "-H", "newc"], cwd=root, input=files.encode(),
                          capture_output=True, check=True).stdout
    with gzip.open(cpio, "wb", compresslevel=1) as f:
        f.write(data)
    print(vmlinuz)


if __name__ == "__main__":
    main()
