"""The one-sample reduced contact QP with its structure kept (``ReducedQPCache``) against the readable forms.

Reference: :func:`~octopod_ros.core.dynamics.contact_reduced.reduced_qp` (the matrices, bit for bit),
on ticks of the thesis walk with different stance patterns and two ground normals. (The balance
controller's equality-constrained optimum, which replaced this cache's KKT solve, is tested in
test/octopod_ros/core/control/test_fast_paths.py.)
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from octopod_ros.core import BodyKinematics, assemble_blocks
from octopod_ros.core.dynamics.contact_model import ContactModel
from octopod_ros.core.dynamics.contact_reduced import reduced_qp
from octopod_ros.core.dynamics.newton_euler import NEBlocks, NERhs
from octopod_ros.core.dynamics.reduced_cache import ReducedQPCache
from octopod_ros.core.dynamics.reduction import chain_reduction

from ...oracles import walk_case

TICKS = (0, 150, 777, 1200, 2001, 2043, 2500, 3999)  # rest (all feet down), different swing pairs
TILTED = np.tile([0.0, np.sin(0.3), np.cos(0.3)], (8, 1))


def _one(k: int, n_rhs: int = 1) -> tuple[NEBlocks, Any]:
    """The system of tick k with a leading axis 1 and its chain reduction for n_rhs right-hand sides."""
    wc = walk_case()
    kin = BodyKinematics(*(np.asarray(f)[k:k + 1] for f in wc.bk))
    blocks = assemble_blocks(wc.params, kin, wc.plan.stance[k:k + 1])
    rhs = [NERhs(blocks.b_mod * (1.0 + 0.1 * j), blocks.b_leg * (1.0 - 0.05 * j)) for j in range(n_rhs)]
    return blocks, chain_reduction(blocks, rhs)


@pytest.mark.parametrize('n_rhs', [1, 10])
def test_matrices_are_those_of_reduced_qp_bit_for_bit(n_rhs: int) -> None:
    model = ContactModel(mu=0.8)
    cache = ReducedQPCache()
    for _ in range(2):  # the second pass reads every pattern from the cache
        for k in TICKS:
            for normals in (np.tile([0.0, 0.0, 1.0], (8, 1)), TILTED):
                blocks, red = _one(k, n_rhs)
                ref = reduced_qp(blocks, red, normals[None], model)
                fast = cache.reduced_qp(blocks, red, normals, model)
                for name, a, b in zip(ref._fields, ref, fast, strict=True):
                    np.testing.assert_array_equal(a, b, err_msg=name)
