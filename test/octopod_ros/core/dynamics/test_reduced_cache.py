"""The one-sample reduced contact QP with its structure kept (``ReducedQPCache``) against the readable forms.

References: :func:`~octopod_ros.core.dynamics.contact_reduced.reduced_qp` (the matrices, bit for bit)
and one DAQP solve of the QP (the optimum, to 1e-9), on the thesis walk, whose ticks need μ up to
1.54: at μ = 1 some have active friction rows (the DAQP branch of the fast solve), the others not
(its KKT branch).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from octopod_ros.core import BodyKinematics, assemble_blocks
from octopod_ros.core.dynamics.contact_model import ContactModel
from octopod_ros.core.dynamics.contact_reduced import daqp_solve, reduced_qp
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


def _daqp(H: Any, f: Any, A: Any, b: Any, G: Any, h: Any) -> Any:
    z, flag, _, _ = daqp_solve(H, f, np.concatenate([A, G]), np.concatenate([b, h]),
                               np.concatenate([b, np.full(h.size, -np.inf)]), A.shape[0], None)
    return z if flag == 1 else None


def test_solve_equals_daqp_on_both_branches() -> None:
    """The equality-constrained optimum where no contact row binds, DAQP's answer elsewhere: the same z."""
    cache = ReducedQPCache()
    branches = set()
    for mu in (1.0, 2.0):
        model = ContactModel(mu=mu)
        for k in range(0, 4000, 97):
            blocks, red = _one(k)
            qp = cache.reduced_qp(blocks, red, np.tile([0.0, 0.0, 1.0], (8, 1)), model)
            args = (qp.H[0], qp.f[0], qp.A_eq[0], qp.b_eq[0], qp.C[0], qp.d)
            z, iters = cache.solve(*args)
            ref = _daqp(*args)
            assert (z is None) == (ref is None)
            if z is not None:
                np.testing.assert_allclose(z, ref, rtol=0, atol=1e-9)
            branches.add('kkt' if iters == 0 else 'daqp')
    assert branches == {'kkt', 'daqp'}


def test_infeasible_qp_gives_none() -> None:
    cache = ReducedQPCache()
    blocks, red = _one(1200)
    model = ContactModel(mu=0.01, f_min=50.0)  # no foot can carry 50 N at once with almost no friction
    qp = cache.reduced_qp(blocks, red, np.tile([0.0, 0.0, 1.0], (8, 1)), model)
    args = (qp.H[0], qp.f[0], qp.A_eq[0], qp.b_eq[0], qp.C[0], qp.d)
    assert _daqp(*args) is None
    z, iters = cache.solve(*args)
    assert z is None
    assert iters > 0  # the KKT optimum broke a row; DAQP found no feasible point
