#!/usr/bin/env bash
# Set up (idempotent, needs the registries), then run the demo graphs offline and write the bags
# and figures under output/ (see README).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
bash scripts/setup.sh
. scripts/env.sh
# the project's own runs never look beyond this machine, whatever the caller's environment says
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
unset ROS_STATIC_PEERS
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 90 + 1 ))}"
exec bash scripts/netns.sh python -m closed_chain_sim.demo "$@"
