#!/usr/bin/env bash
# Package metadata beside the sources (closed_chain_sim.egg-info/, idempotent): a source checkout
# on PYTHONPATH (scripts/env.sh) then sees the robot entry points of setup.py
# (closed_chain_sim.runtime.graph.registry). scripts/setup.sh runs it; an installed package (colcon
# build, pip install) has its own metadata and does not need it.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
PY=${PYTHON:-$top/.venv/bin/python}
want=$(cat setup.py setup.cfg | sha256sum | cut -d' ' -f1)
stamp="$top/closed_chain_sim.egg-info/.setup-stamp"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "[setup] writing the package metadata (closed_chain_sim.egg-info)"
  "$PY" setup.py -q egg_info
  echo "$want" > "$stamp"
fi
