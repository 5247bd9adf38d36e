"""The rosbags typestore of the suite: ROS 2 Jazzy types plus ``closed_chain_sim_msgs``.

The ``.msg`` text registered here is the very file rosidl built the Python classes from
(``share/closed_chain_sim_msgs/msg``), so the bags embed the same definitions and RIHS01 hashes.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from ..nodes.env import MSGS_PACKAGE, msg_definition_dirs
from .cdr_plan import DTYPES, fields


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


def default_message(store: Typestore, typename: str) -> Any:
    """A rosbags message of ``typename`` with every field at its ROS default: 0, False, '', empty
    sequences (numpy arrays for primitives, as rosbags decodes them), fixed arrays of zeros."""
    values: dict[str, Any] = {}
    for f in fields(store, typename):
        if f.array:
            n = f.length or 0
            values[f.name] = [default_message(store, f.kind) for _ in range(n)] if f.message else \
                [''] * n if f.kind == 'string' else np.zeros(n, dtype=DTYPES[f.kind])
        elif f.message:
            values[f.name] = default_message(store, f.kind)
        else:
            values[f.name] = '' if f.kind == 'string' else False if f.kind == 'bool' else \
                0.0 if f.kind.startswith('float') else 0
    return store.types[typename](**values)
