# Source this file (bash): the project's runtime environment on top of scripts/setup.sh.
# Keeps DDS on this machine unless the user chose otherwise (DEVELOPERS.md, "Network").
_cc_top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
_cc_msgs="$_cc_top/install/closed_chain_sim_msgs"
export VIRTUAL_ENV="$_cc_top/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
export PYTHONPATH="$_cc_top:$_cc_msgs/lib/python3.11/site-packages${PYTHONPATH:+:$PYTHONPATH}"
export LD_LIBRARY_PATH="$_cc_msgs/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export AMENT_PREFIX_PATH="$_cc_msgs:$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export MPLBACKEND="${MPLBACKEND:-Agg}"
unset _cc_top _cc_msgs
