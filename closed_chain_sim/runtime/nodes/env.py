"""Process environment for every entry point that creates a ROS node (DEVELOPERS.md, "Network").

DDS discovery must never leave this machine: unless the user chose a range themselves,
``ROS_AUTOMATIC_DISCOVERY_RANGE`` is set to ``LOCALHOST`` before ``rclpy.init``. Fast DDS reads the
suite's profiles (:data:`FASTDDS_PROFILES`: the history memory policy of writers and readers,
docs/decisions/reliability-dds-history-memory.md) unless the user set profiles of their own.
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
MSGS_PACKAGE = 'closed_chain_sim_msgs'
FASTDDS_PROFILES = Path(__file__).with_name('fastdds_profiles.xml')
"""The suite's Fast DDS profiles: rmw_fastrtps's own settings, but DYNAMIC history memory on the marker topics."""
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE',
                     'RMW_FASTRTPS_USE_QOS_FROM_XML')
"""The variables by which a user configures Fast DDS from XML: if any is set, the suite sets none."""


def ensure_dds_profiles() -> None:
    """Let Fast DDS read :data:`FASTDDS_PROFILES` (``FASTRTPS_DEFAULT_PROFILES_FILE`` and
    ``RMW_FASTRTPS_USE_QOS_FROM_XML=1``), unless the user set any of :data:`PROFILE_VARIABLES`:
    their own profiles (or ``RMW_FASTRTPS_USE_QOS_FROM_XML=0``: rmw_fastrtps's defaults) are kept.
    Other RMW implementations ignore both variables. Without the file (an install that dropped it)
    nothing is set: ``RMW_FASTRTPS_USE_QOS_FROM_XML=1`` without profiles would give Fast DDS's
    defaults, not rmw_fastrtps's."""
    if FASTDDS_PROFILES.is_file() and not any(name in os.environ for name in PROFILE_VARIABLES):
        os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(FASTDDS_PROFILES)
        os.environ['RMW_FASTRTPS_USE_QOS_FROM_XML'] = '1'


def ensure_local_dds() -> None:
    """Default ``ROS_AUTOMATIC_DISCOVERY_RANGE`` to ``LOCALHOST`` (a user's own value is kept) and
    the suite's DDS profiles (:func:`ensure_dds_profiles`)."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ensure_dds_profiles()


def force_local_dds() -> None:
    """``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and no ``ROS_STATIC_PEERS``, whatever the caller
    set: the project's own runs (benches; ``make test`` and ``make demo`` do the same in their
    scripts) never look beyond this machine; the suite's DDS profiles unless the caller set their own."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)
    ensure_dds_profiles()


def msg_definition_dirs() -> list[Path]:
    """Folders holding the suite's ``.msg`` files: installed share dirs first, then the source tree."""
    dirs = [
        Path(prefix) / 'share' / MSGS_PACKAGE / 'msg'
        for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
        if prefix
    ]
    dirs.append(REPO_ROOT / 'msg_defs' / 'msg')
    return [d for d in dirs if d.is_dir()]
