"""The rosbags typestore of the suite: ROS 2 Jazzy types plus ``closed_chain_sim_msgs``.

The ``.msg`` text registered here is the very file rosidl built the Python classes from
(``share/closed_chain_sim_msgs/msg``), so the bags embed the same definitions and RIHS01 hashes.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from ..nodes.env import MSGS_PACKAGE, msg_definition_dirs


@cache
def suite_typestore() -> Typestore:
    """Return the (cached) Jazzy typestore with the suite's own messages registered.

    Raises:
        FileNotFoundError: the ``.msg`` files of ``closed_chain_sim_msgs`` are nowhere to be found.
    """
    store = get_typestore(Stores.ROS2_JAZZY)
    dirs = msg_definition_dirs()
    if not dirs:
        msg = f'no msg/ folder of {MSGS_PACKAGE} on AMENT_PREFIX_PATH or in the source tree'
        raise FileNotFoundError(msg)
    types: dict[str, Any] = {}  # rosbags' field definitions by type name
    for path in sorted(dirs[0].glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'{MSGS_PACKAGE}/msg/{path.stem}'))
    store.register(types)
    return store
