#!/usr/bin/env bash
# SocketCAN integration test in a qemu guest (this host kernel has no CAN).
#
#   [GK_LOAD_CANDUMP=1] bash host_tests/vcan/run_guest_test.sh [LOAD_SECONDS]   (default 10; CI 60)
#
# Needs: qemu-system-x86, linux-image-amd64, busybox-static, can-utils (apt), the project
# built (make) and its venv (make venv). Boots Debian's kernel under TCG with a busybox
# initramfs; the guest mounts the host tree read-only over 9p, runs the python bridge over
# socketcan on vcan0 and the C-only `gyrokit can-stream` while candump -L records; the
# records are decoded and checked here on the host. Every wait is bounded; < 3 minutes.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
LOAD_S="${1:-10}"
PY="$ROOT/.venv/bin/python"
WORK="$(mktemp -d /tmp/gk_vcan.XXXXXX)"
OUT="$WORK/out"
mkdir -p "$OUT"
trap 'rm -rf "$WORK"' EXIT
for tool in qemu-system-x86_64 busybox candump; do
  command -v "$tool" >/dev/null || { echo "guest test: $tool missing (apt-get install qemu-system-x86 busybox-static can-utils)"; exit 2; }
done
[ -x "$ROOT/build/bin/gyrokit" ] || { echo "guest test: build/bin/gyrokit missing (make)"; exit 2; }
[ -x "$PY" ] || { echo "guest test: $PY missing (make venv)"; exit 2; }
echo "$LOAD_S" > "$OUT/load_s"
echo "${GK_LOAD_CANDUMP:-0}" > "$OUT/load_candump"   # 1: candump also records the load phase (slower under TCG)

t0=$(date +%s)
VMLINUZ="$(python3 "$ROOT/host_tests/vcan/build_initramfs.py" "$WORK")"
echo "== guest: kernel $VMLINUZ, initramfs $(du -h "$WORK/initramfs.cpio.gz" | cut -f1)"
# boot ~20 s, python bridge ~50 s under TCG, C path ~5 s, load LOAD_S s on an idle host: the
# 20 s CI run takes ~110 s. Emulation slows down when the host is busy (the paced sender then
# falls behind but still sends every frame), so the bound allows 3x the load time.
budget=$(( 3 * LOAD_S + 300 ))
set +e
timeout --kill-after=5 "$budget" qemu-system-x86_64 \
  -accel tcg,thread=multi -smp 2 -m 1536 -nographic -no-reboot \
  -kernel "$VMLINUZ" -initrd "$WORK/initramfs.cpio.gz" \
  -append "console=ttyS0 quiet loglevel=3 panic=-1 gk_root=$ROOT gk_out=$OUT" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap,id=hostroot \
  -virtfs local,path="$OUT",mount_tag=gkout,security_model=none,id=gkout \
  -nic none < /dev/null 2>&1 | tee "$WORK/console.txt" | grep --line-buffered -E "GUEST|sent|received|streaming|note:"
qrc=${PIPESTATUS[0]}
set -e
echo "== guest finished (qemu exit $qrc) after $(( $(date +%s) - t0 )) s"
grep -q "GUEST: done" "$WORK/console.txt" || { echo "guest test: the guest did not finish"; tail -30 "$WORK/console.txt"; exit 1; }

echo "== host: decode and check the guest's records"
"$PY" "$ROOT/host_tests/vcan/check_records.py" "$OUT" "$LOAD_S"
