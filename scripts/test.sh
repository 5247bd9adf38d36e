#!/usr/bin/env bash
# Set up (idempotent, needs the registries), then run the whole test suite offline.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
bash scripts/setup.sh
. scripts/env.sh
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 90 + 1 ))}"
set +e
bash scripts/netns.sh python -m pytest -q -p no:cacheprovider "$@"
code=$?
set -e
if [ "$code" -eq 5 ]; then echo "[test] pytest collected no tests"; code=0; fi
exit "$code"
