#!/usr/bin/env bash
# Set up (idempotent, needs the registries), lint (ruff, mypy: the config in pyproject.toml), then run
# the whole test suite offline. A lint finding fails the command before the tests run.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
bash scripts/setup.sh
. scripts/env.sh
# the project's own runs never look beyond this machine, whatever the caller's environment says
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
unset ROS_STATIC_PEERS
echo "[test] ruff check ."
ruff check .
echo "[test] mypy closed_chain_sim octopod_ros diamond_ros"
mypy closed_chain_sim octopod_ros diamond_ros
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 90 + 1 ))}"
set +e
# the suite waits on child processes and DDS as much as it computes: TEST_WORKERS parallel workers
# (pytest-xdist; a test file stays on one worker, so its module fixtures run once), 1 = serial
workers="${TEST_WORKERS:-3}"
parallel=()
if [ "$workers" -gt 1 ]; then parallel=(-n "$workers" --dist loadfile); fi
bash scripts/netns.sh python -m pytest -q -p no:cacheprovider "${parallel[@]}" "$@"
code=$?
set -e
if [ "$code" -eq 5 ]; then echo "[test] pytest collected no tests"; code=0; fi
exit "$code"
