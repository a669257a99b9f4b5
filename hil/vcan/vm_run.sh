#!/usr/bin/env bash
# Run a command inside a small VM whose kernel has vcan, for machines whose own kernel has no SocketCAN
# (CONFIG_CAN unset). The VM shares the host's file system, so the command sees this checkout and its .venv.
#
# Usage: hil/vcan/vm_run.sh 'COMMAND'      e.g. hil/vcan/vm_run.sh '.venv/bin/pytest -m socketcan'
#
# Recipe (measured in docs/hil.md): Debian qemu-system-x86 + linux-image-amd64 + busybox-static, PyPI virtme-ng,
# TCG emulation (--disable-kvm: KVM is exposed here but hangs at boot). Installs what is missing, as root.
set -euo pipefail
cmd="${1:?usage: vm_run.sh COMMAND}"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
vng_venv="${DUV_VNG_VENV:-$root/.venv-vng}"

need_apt=()
command -v qemu-system-x86_64 >/dev/null || need_apt+=(qemu-system-x86)
ls /boot/vmlinuz-* >/dev/null 2>&1 || need_apt+=(linux-image-amd64)
[ -x /bin/busybox ] && busybox --list >/dev/null 2>&1 && dpkg -s busybox-static >/dev/null 2>&1 || need_apt+=(busybox-static)
if [ "${#need_apt[@]}" -gt 0 ]; then
    echo "[vm_run] installing ${need_apt[*]}" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${need_apt[@]}" >/dev/null
fi
if [ ! -x "$vng_venv/bin/vng" ]; then
    echo "[vm_run] installing virtme-ng into $vng_venv" >&2
    python3 -m venv "$vng_venv"
    "$vng_venv/bin/pip" install --quiet -r "$here/requirements-vm.txt"
fi
kernel="$(ls -1 /boot/vmlinuz-* | sort -V | tail -n 1)"
echo "[vm_run] booting $kernel (TCG) for: $cmd" >&2
export PATH="$vng_venv/bin:$PATH"
# The VM's exit status is the command's: vng propagates it (PIPESTATUS). Its stdout and stderr go through a
# pipe because, given a regular file, the VM's console rewrote the file from its start: `.ci/run > log` lost
# everything written before the VM booted.
vng --disable-kvm --run "$kernel" --memory 2G --cpus 2 --exec \
    "modprobe vcan && ip link add dev vcan0 type vcan && ip link set up vcan0 && cd '$root' && DUV_SOCKETCAN=vcan0 $cmd" 2>&1 | cat
exit "${PIPESTATUS[0]}"
