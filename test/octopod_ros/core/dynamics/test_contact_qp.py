"""Contact-feasible force distribution against independent references.

References: global force balance (Σ F07 = weight at rest), the thesis' minimum-norm solution where
it already satisfies the contact conditions, a dense Clarabel solve of the full 342-unknown
problem (pyramid in generator form; exact second-order cone), and the dense ``A x = b`` of
``to_dense``. The thesis walk (3 m, 40 s, 100 Hz) is solved once per module.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError, ShapeError, SingularityError
from octopod_ros.core import BodyKinematics, assemble_blocks, solve_min_norm, tilted_plane, to_dense
from octopod_ros.core.dynamics.contact_qp import (
    DEFAULT_MU,
    ContactModel,
    chain_reduction,
    check_distribution,
    contact_violation,
    solve_contact_qp,
    solve_force_distribution,
)
from octopod_ros.core.dynamics.walk_contact import walk_force_distribution

from ...oracles import r1_case, walk_case
from ...oracles.clarabel_contact import dense_contact_qp, least_friction_excess

UP = np.tile([0.0, 0.0, 1.0], (8, 1))
ALL_DOWN = np.ones(8, dtype=bool)
TOL_N = 1e-7  # contact conditions [N]
REL_RES = 1e-8  # A x = b, relative (goal)


def _rel_residual(blocks: Any, x: Any) -> Any:
    A, b = to_dense(blocks)
    r = np.einsum('...ij,...j->...i', A, x) - b
    return np.linalg.norm(r, axis=-1) / np.linalg.norm(b, axis=-1)


def _tangential(F: Any, n: Any) -> Any:
    fn = np.einsum('...j,...j->...', F, n)
    return np.linalg.norm(F - fn[..., None] * n, axis=-1), fn


def _walk_blocks(sl: Any, *, stance: Any = None, static: Any = False) -> Any:
    wc = walk_case()
    kin = BodyKinematics(*(np.asarray(f)[sl] for f in wc.bk))
    return assemble_blocks(wc.params, kin, wc.plan.stance[sl] if stance is None else stance, static=static)


@pytest.fixture(scope='module')
def walk_default() -> Any:
    wc = walk_case()
    return walk_force_distribution(wc.params, wc.plan, body_kin=wc.bk)


@pytest.fixture(scope='module')
def walk_min_norm() -> Any:
    wc = walk_case()
    return walk_force_distribution(wc.params, wc.plan, distribution='min_norm', body_kin=wc.bk)


# ------------------------------------------------------------------------------------ sign, statics
@pytest.mark.parametrize('euler1', [(0.0, 0.0, 0.0), (0.03, -0.02, 0.05)])
def test_static_all_feet_down_pushes_and_carries_the_weight(euler1: Any) -> None:
    case = r1_case(euler1=euler1)
    blocks = assemble_blocks(case.params, case.bk, ALL_DOWN, static=True)
    cs = solve_contact_qp(blocks, UP)
    weight = case.params.total_mass * case.params.g
    F = cs.solution.F07
    assert cs.feasible
    np.testing.assert_allclose(F.sum(axis=0), [0.0, 0.0, weight], atol=1e-9 * weight)
    # every foot pushes (F_07 = ground on foot, docs/decisions/octopod-dynamics-body-equations.md)
    assert np.all(F[:, 2] > 1.0)
    # the minimum-norm solution is already feasible here, so both are the same point
    mn = solve_min_norm(blocks)
    assert not contact_violation(mn.F07, ALL_DOWN, UP, ContactModel())[1].any()
    np.testing.assert_allclose(cs.solution.x, mn.x, rtol=0, atol=1e-6 * np.abs(mn.x).max())


def test_static_walk_postures_all_feet_down_agree_with_min_norm() -> None:
    sl = slice(0, 4001, 400)
    blocks = _walk_blocks(sl, stance=np.ones((11, 8), dtype=bool), static=True)
    cs = solve_contact_qp(blocks, UP)
    mn = solve_min_norm(blocks)
    normal, friction = contact_violation(mn.F07, blocks.stance, UP, ContactModel())
    ok = ~(normal + friction > 0).any(axis=1)
    assert ok.sum() >= 8  # the comparison is not vacuous
    scale = np.abs(mn.x[ok]).max(axis=1, keepdims=True)
    assert np.all(np.abs(cs.solution.x[ok] - mn.x[ok]) <= 1e-6 * scale)
    assert np.all(cs.feasible)


def test_pushing_on_a_slope_uses_the_surface_normal() -> None:
    case = r1_case(euler1=(0.0, -0.1, 0.0))  # module pitched like a 0.1 rad slope under it
    blocks = assemble_blocks(case.params, case.bk, ALL_DOWN, static=True)
    surface = tilted_plane(0.1, 0.0)
    n = surface.normal(np.zeros((8, 3)))
    assert n[0, 0] < -0.05  # a real tilt
    cs = solve_contact_qp(blocks, n, ContactModel(mu=0.5))
    assert cs.feasible
    F = cs.solution.F07
    ft, fn = _tangential(F, n)
    assert np.all(fn > 1.0) and np.all(ft <= 0.5 * fn + TOL_N)
    weight = case.params.total_mass * case.params.g
    np.testing.assert_allclose(F.sum(axis=0), [0.0, 0.0, weight], atol=1e-9 * weight)


# ------------------------------------------------------------------------------------ the whole walk
def test_whole_walk_contact_conditions_hold_where_feasible_and_no_foot_ever_pulls(walk_default: Any) -> None:
    w, st = walk_default, walk_case().plan.stance
    F, n = w.dynamics.F07, w.normals
    ft, fn = _tangential(F, n)
    mu = w.model.mu
    assert np.all(fn[st] >= w.model.f_min - TOL_N)  # unilateral contact on every tick (kept in the fallback)
    inside = ft <= mu * fn + TOL_N
    assert np.all(inside[st & w.feasible[:, None]])  # true cone, not only the pyramid
    assert np.all(np.abs(F[~st]) == 0.0)
    assert np.all(w.dynamics.residual <= REL_RES * 1e3)  # |b| ~ 1e3 on the walk; relative check below
    rel = _rel_residual(_walk_blocks(slice(0, 4001, 97)), w.dynamics.solution.x[::97])
    assert rel.max() <= REL_RES
    # thesis walk at mu = 1: infeasible only around the fastest part (the plan's swings), few ticks
    bad = np.flatnonzero(~w.feasible)
    assert 0 < bad.size < 0.05 * st.shape[0]
    assert np.all(np.maximum(w.normal_violation, w.friction_violation)[w.feasible] <= TOL_N)
    assert w.model.mu == DEFAULT_MU


def test_whole_walk_is_feasible_with_enough_friction() -> None:
    wc = walk_case()
    w = walk_force_distribution(wc.params, wc.plan, body_kin=wc.bk, model=ContactModel(mu=2.0))
    st = wc.plan.stance
    ft, fn = _tangential(w.dynamics.F07, w.normals)
    assert np.all(w.feasible) and not any(w.messages)
    assert np.all(fn[st] >= -TOL_N) and np.all(ft[st] <= 2.0 * fn[st] + TOL_N)
    assert w.dynamics.residual.max() < 1e-9


def test_agrees_with_min_norm_wherever_the_thesis_forces_are_feasible(walk_default: Any, walk_min_norm: Any) -> None:
    ok = walk_min_norm.feasible
    assert 1000 < ok.sum() < ok.size  # both kinds of samples are there
    x_qp, x_mn = walk_default.dynamics.solution.x[ok], walk_min_norm.dynamics.solution.x[ok]
    scale = np.abs(x_mn).max(axis=1)
    assert np.max(np.abs(x_qp - x_mn).max(axis=1) / scale) <= 1e-6
    # the thesis distribution pulls on some ticks, the contact QP on none
    assert _pulling_ticks(walk_min_norm) > 50 and _pulling_ticks(walk_default) == 0


def _pulling_ticks(w: Any) -> int:
    return int((w.dynamics.F07[..., 2] < -TOL_N).any(axis=1).sum())


def test_infeasible_samples_are_certified_by_the_dense_reference(walk_default: Any) -> None:
    """Clarabel on the full 342-unknown problem agrees on the feasible/infeasible verdict and on x."""
    sl = slice(1900, 2100, 4)
    blocks = _walk_blocks(sl)
    A, b = to_dense(blocks)
    feasible = walk_default.feasible[sl]
    x = walk_default.dynamics.solution.x[sl]
    assert (~feasible).sum() >= 3 and feasible.sum() >= 20
    for k in range(A.shape[0]):
        x_ref, status = dense_contact_qp(A[k], b[k], blocks.stance[k], UP, mu=DEFAULT_MU)
        assert (x_ref is not None) == feasible[k], (k, status)
        if x_ref is not None:
            assert np.abs(x[k] - x_ref).max() <= 1e-6 * np.abs(x_ref).max()


def test_dense_reference_agrees_on_static_and_dynamic_samples_with_options() -> None:
    for static, model in ((False, ContactModel(mu=2.0, f_min=5.0, faces=6)), (True, ContactModel(mu=0.6))):
        blocks = _walk_blocks(slice(500, 3500, 600), static=static)
        cs = solve_contact_qp(blocks, UP, model)
        A, b = to_dense(blocks)
        assert np.all(cs.feasible)
        for k in range(A.shape[0]):
            x_ref, _ = dense_contact_qp(A[k], b[k], blocks.stance[k], UP, mu=model.mu, f_min=model.f_min,
                                        faces=model.faces)
            assert np.abs(cs.solution.x[k] - x_ref).max() <= 1e-6 * np.abs(x_ref).max()
        assert _rel_residual(blocks, cs.solution.x).max() <= REL_RES


def test_the_inscribed_pyramid_is_inside_the_exact_cone() -> None:
    """Feasible for the pyramid ⇒ feasible for the exact cone; near the limit only the cone is."""
    blocks = _walk_blocks(slice(1985, 1986))
    A, b = to_dense(blocks)
    st = blocks.stance[0]
    assert dense_contact_qp(A[0], b[0], st, UP, mu=1.62)[0] is not None
    assert dense_contact_qp(A[0], b[0], st, UP, mu=1.62, cone='soc')[0] is not None
    assert dense_contact_qp(A[0], b[0], st, UP, mu=1.56)[0] is None  # the pyramid needs more
    assert dense_contact_qp(A[0], b[0], st, UP, mu=1.56, cone='soc')[0] is not None
    assert not solve_contact_qp(blocks, UP, ContactModel(mu=1.56)).feasible[0]
    assert solve_contact_qp(blocks, UP, ContactModel(mu=1.62)).feasible[0]


# ------------------------------------------------------------------------------------ infeasibility
def test_infeasible_case_gives_a_clear_answer_and_the_least_violation_fallback() -> None:
    sl = slice(1980, 1984)  # the body accelerates, two legs swing
    blocks = _walk_blocks(sl)
    times = walk_case().plan.t[sl]
    model = ContactModel(mu=0.01)
    cs = solve_contact_qp(blocks, UP, model, times=times, first_index=1980)
    assert not cs.feasible.any()
    assert cs.messages[0].startswith('contact QP infeasible at sample 1980 (t = 19.800 s): no force distribution '
                                     'satisfies the contact conditions; fallback: the least-violation')
    assert 'friction |F_t| =' in cs.messages[0] and 'mu = 0.01 4-face pyramid' in cs.messages[0]
    assert cs.message.count('\n') == 3  # one line per sample
    for leg in np.flatnonzero(cs.friction_violation[0] > 1e-3):
        assert f'leg {leg + 1} friction' in cs.messages[0]
    # the fallback still solves A x = b, keeps every foot pushing, and is the least violation
    assert _rel_residual(blocks, cs.solution.x).max() <= REL_RES
    _, fn = _tangential(cs.solution.F07, UP)
    assert np.all(fn[blocks.stance] >= -TOL_N)
    A, b = to_dense(blocks)
    for k in range(A.shape[0]):
        least = least_friction_excess(A[k], b[k], blocks.stance[k], UP, mu=0.01)
        ours = _pyramid_excess_sq(cs.solution.F07[k], blocks.stance[k], model)
        assert least > 1.0 and ours <= least * (1 + 1e-6) + 1e-3
    mn = solve_min_norm(blocks)
    assert all(_pyramid_excess_sq(cs.solution.F07[k], blocks.stance[k], model)
               < _pyramid_excess_sq(mn.F07[k], blocks.stance[k], model) for k in range(4))


def _pyramid_excess_sq(F: Any, stance: Any, model: Any) -> Any:
    k = model.faces
    phi = np.pi / k + 2 * np.pi * np.arange(k) / k
    rows = F[:, 0:1] * np.cos(phi) + F[:, 1:2] * np.sin(phi)  # (8, k) on the plane: t1 = x, t2 = y
    ex = np.maximum(rows - model.mu * np.cos(np.pi / k) * F[:, 2:3], 0.0)[stance]
    return float((ex ** 2).sum())


def test_normal_condition_is_relaxed_only_when_pushing_alone_is_impossible() -> None:
    blocks = _walk_blocks(slice(1985, 1986))
    cs = solve_contact_qp(blocks, UP, ContactModel(mu=2.0, f_min=150.0))  # 6 feet x 150 N > weight
    assert not cs.feasible[0]
    assert cs.normal_violation.max() > 1.0
    assert 'normal force F.n =' in cs.messages[0] and 'f_min = 150 N' in cs.messages[0]
    assert _rel_residual(blocks, cs.solution.x).max() <= REL_RES


def test_min_norm_distribution_reports_its_violations() -> None:
    blocks = _walk_blocks(slice(1985, 1987))
    cs = solve_force_distribution(blocks, 'min_norm', UP, times=[19.85, 19.86], first_index=1985)
    mn = solve_min_norm(blocks, refine=False)
    np.testing.assert_array_equal(cs.solution.x, mn.x)
    assert not cs.feasible.any()
    assert cs.messages[0].startswith('minimum-norm distribution outside the contact conditions at sample 1985 '
                                     '(t = 19.850 s): leg 1 normal force F.n = ')


# ------------------------------------------------------------------------------------ warm start
def test_warm_start_gives_the_cold_answer_with_fewer_iterations() -> None:
    blocks = _walk_blocks(slice(1800, 2200))
    warm = solve_contact_qp(blocks, UP, warm=True)
    cold = solve_contact_qp(blocks, UP, warm=False)
    np.testing.assert_array_equal(warm.feasible, cold.feasible)
    scale = np.abs(cold.solution.x).max(axis=1)
    assert np.max(np.abs(warm.solution.x - cold.solution.x).max(axis=1) / scale) <= 1e-9
    assert warm.iterations.sum() < cold.iterations.sum()
    # chaining calls through ContactSolution.warm is the same as one call
    first = solve_contact_qp(NEBlocks_slice(blocks, slice(0, 200)), UP)
    second = solve_contact_qp(NEBlocks_slice(blocks, slice(200, 400)), UP, warm_start=first.warm)
    np.testing.assert_array_equal(np.r_[first.iterations, second.iterations], warm.iterations)


def NEBlocks_slice(blocks: Any, sl: Any) -> Any:
    return type(blocks)(*(a[sl] for a in blocks))


# ------------------------------------------------------------------------------------ structure, API
def test_chain_reduction_satisfies_the_body_rows_for_any_u() -> None:
    blocks = _walk_blocks(slice(1200, 1203))
    red = chain_reduction(blocks)
    rng = np.random.default_rng(9)
    u = rng.normal(scale=50.0, size=(3, 8, 12)) * np.c_[blocks.mask[:, :336].reshape(3, 8, 42)[..., 24:30],
                                                       blocks.mask[:, :336].reshape(3, 8, 42)[..., 36:42]]
    xc = np.einsum('nlku,nlu->nlk', red.T, u) + red.t[..., 0]
    x = np.concatenate([xc.reshape(3, -1), np.zeros((3, 6))], axis=1)
    A, b = to_dense(blocks)
    body = slice(12, 252)  # the 240 rows of bodies 3i..7i
    r = np.einsum('nij,nj->ni', A[:, body], x) - b[:, body]
    assert np.abs(r).max() <= 1e-10 * np.abs(b).max()


def test_one_sample_without_time_axis() -> None:
    case = r1_case()
    blocks = assemble_blocks(case.params, case.bk, ALL_DOWN, static=True)
    cs = solve_force_distribution(blocks, 'contact_qp', (0.0, 0.0, 1.0))
    assert cs.solution.x.shape == (342,) and cs.feasible.shape == () and cs.normal_violation.shape == (8,)
    assert cs.message == '' and cs.messages == ('',)
    assert cs.warm is not None


@pytest.mark.parametrize(('kwargs', 'match'), [
    ({'mu': 0.0}, r'mu = 0\.0: must be a finite number > 0'),
    ({'mu': float('nan')}, r'mu = nan: must be a finite number > 0'),
    ({'f_min': -1.0}, r'f_min = -1\.0: must be a finite number >= 0'),
    ({'faces': 2}, r'faces = 2: the friction pyramid needs an integer number of faces >= 3'),
    ({'faces': 4.0}, r'faces = 4\.0: the friction pyramid needs an integer'),
])
def test_contact_model_refuses_bad_values(kwargs: Any, match: Any) -> None:
    with pytest.raises(ParameterError, match=match):
        ContactModel(**kwargs)


@pytest.mark.parametrize('distribution', ['min_norm', 'contact_qp'])
def test_no_foot_on_the_ground_is_a_singularity_error(distribution: str) -> None:
    """A row-rank deficient (all feet in the air): the same residual check for both distributions."""
    case = r1_case()
    blocks = assemble_blocks(case.params, case.bk, np.zeros(8, dtype=bool), static=True)
    where = {'min_norm': 'min-norm solve', 'contact_qp': 'contact QP'}[distribution]
    with pytest.raises(SingularityError, match=rf'^{where}: A x = b not satisfied at sample \(\): \|A x - b\| = .*'
                                               r'no foot on the ground'):
        solve_force_distribution(blocks, distribution, UP)


def test_bad_distribution_and_normals_are_refused() -> None:
    with pytest.raises(ParameterError, match=r"force_distribution = 'qp': expected one of \['min_norm', 'contact_qp"):
        check_distribution('qp')
    blocks = _walk_blocks(slice(0, 2))
    with pytest.raises(ShapeError, match=r'normals: expected \(\.\.\., 8, 3\), got \(8, 2\)'):
        solve_contact_qp(blocks, np.ones((8, 2)))
    zero = np.tile(UP, (2, 1, 1))
    zero[0, 3] = 0.0
    with pytest.raises(ShapeError, match=r'normals: zero vector at index \(0, 3\)'):
        solve_contact_qp(blocks, zero)
    nan = UP.copy()
    nan[1, 0] = np.nan
    with pytest.raises(ShapeError, match=r'normals: non-finite value .*nan.* at index \(1, 0\)'):
        solve_contact_qp(blocks, nan)
    wc = walk_case()
    with pytest.raises(ParameterError, match=r'chunk: expected an integer >= 1, got 0'):
        walk_force_distribution(wc.params, wc.plan, body_kin=wc.bk, chunk=0)
