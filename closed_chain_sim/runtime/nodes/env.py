"""Process environment for every entry point that creates a ROS node (DEVELOPERS.md, "Network").

DDS discovery must never leave this machine: unless the user chose a range themselves,
``ROS_AUTOMATIC_DISCOVERY_RANGE`` is set to ``LOCALHOST`` before ``rclpy.init``.
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
MSGS_PACKAGE = 'closed_chain_sim_msgs'


def ensure_local_dds() -> None:
    """Default ``ROS_AUTOMATIC_DISCOVERY_RANGE`` to ``LOCALHOST`` (a user's own value is kept)."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def force_local_dds() -> None:
    """``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and no ``ROS_STATIC_PEERS``, whatever the caller
    set: the project's own runs (benches; ``make test`` and ``make demo`` do the same in their
    scripts) never look beyond this machine."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)


def msg_definition_dirs() -> list[Path]:
    """Folders holding the suite's ``.msg`` files: installed share dirs first, then the source tree."""
    dirs = [
        Path(prefix) / 'share' / MSGS_PACKAGE / 'msg'
        for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
        if prefix
    ]
    dirs.append(REPO_ROOT / 'msg_defs' / 'msg')
    return [d for d in dirs if d.is_dir()]
