#!/bin/busybox sh
# /init of the guest: load the modules, mount the host tree (9p, read-only) and the output
# share, create vcan0, run guest_test.sh inside the host tree (chroot), power off.
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
echo "GUEST: kernel $(uname -r)"
for m in $(cat /modules.list); do
  insmod /mods/$m || echo "GUEST: insmod $m failed"
done
root=""
out=/tmp
for a in $(cat /proc/cmdline); do
  case "$a" in gk_root=*) root="${a#gk_root=}";; gk_out=*) out="${a#gk_out=}";; esac
done
mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose,msize=262144 hostroot /host || echo "GUEST: 9p mount of the host tree failed"
# The output share goes on its own path inside the host tree (the host made that folder before
# the boot), never over /host/tmp: the project itself may live under /tmp.
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 gkout "/host$out" || echo "GUEST: 9p mount of the output share failed"
mount -t proc proc /host/proc
mount -t sysfs sysfs /host/sys
mount -t devtmpfs devtmpfs /host/dev
ip link add dev vcan0 type vcan && ip link set up vcan0 && echo "GUEST: vcan0 up"
ip -d link show vcan0
if [ -n "$root" ]; then
  chroot /host /bin/sh "$root/host_tests/vcan/guest_test.sh" "$root" "$out"
  echo "GUEST: guest_test.sh exit $?"
fi
sync
echo "GUEST: done"
poweroff -f
