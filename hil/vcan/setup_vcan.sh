#!/usr/bin/env bash
# Bring up a virtual CAN interface on a Linux host whose kernel has SocketCAN (most distributions).
# Usage: sudo hil/vcan/setup_vcan.sh [IFACE]     (default vcan0)
set -euo pipefail
iface="${1:-vcan0}"
modprobe vcan
if ! ip link show "$iface" >/dev/null 2>&1; then
    ip link add dev "$iface" type vcan
fi
ip link set up "$iface"
ip -details link show "$iface"
