#!/bin/sh
# Runs a command in a private network namespace that has only a loopback interface, with multicast
# routed to it, so that LCM's UDP multicast in tests never leaves this host (and two test runs never
# hear each other). Every test that uses udpm:// runs through this script (tests/CMakeLists.txt:
# handarm_add_test(... NETNS)). Needs root or CAP_SYS_ADMIN (unshare -n).
set -eu
if [ "$#" -eq 0 ]; then
  echo "usage: in-netns.sh COMMAND [ARG...]" >&2
  exit 2
fi
exec unshare --net -- sh -eu -c '
  ip link set lo up
  ip route add 224.0.0.0/4 dev lo
  exec "$@"' in-netns "$@"
