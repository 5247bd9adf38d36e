#!/usr/bin/env bash
# Set up (idempotent, needs the registries), then run the demo graphs offline and write the bags
# and figures under output/ (see README).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
bash scripts/setup.sh
. scripts/env.sh
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 90 + 1 ))}"
exec bash scripts/netns.sh python -m closed_chain_sim.demo "$@"
