#!/usr/bin/env bash
# Run a command inside a private network namespace with only loopback up (no traffic can leave
# the machine), when this machine allows it; otherwise run it plainly (DDS is still kept on
# loopback by ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, set by scripts/env.sh).
set -u
if command -v unshare >/dev/null 2>&1 && command -v ip >/dev/null 2>&1 \
   && unshare -n sh -c 'ip link set lo up' >/dev/null 2>&1; then
  echo "[netns] running inside a private network namespace (loopback only)"
  exec unshare -n sh -c 'ip link set lo up && exec "$@"' sh "$@"
fi
echo "[netns] private network namespace unavailable: running plainly (DDS on LOCALHOST)"
exec "$@"
