"""Workspace map, singularity measures and the working rectangle (diamond_ros.core.workspace).

References: the IK itself (reachability on a dense grid), central differences of the IK for J24,
the closed-form decomposition J24 = B⁻¹ A, and a brute-force search for the largest rectangle.
"""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError, UnreachableError
from diamond_ros.core.ik import ik_position
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.workspace import (
    DEFAULT_MIN_LCI,
    Rectangle,
    check_path,
    conditioning,
    flipped_branch,
    largest_rectangle,
    working_rectangle,
    workspace_map,
)

P = APPENDIX_B


@pytest.fixture(scope='module')
def wmap():
    return workspace_map(P)


@pytest.mark.parametrize('p', [P, flipped_branch(P)], ids=['diamond_mode', 'elbows_flipped'])
def test_reach_equals_ik_success_on_a_dense_grid(p):
    """Every grid point (5 mm) is in the map's reachable set exactly where the IK has a solution."""
    m = workspace_map(p, step=0.005)
    grid = np.stack(np.meshgrid(m.xs, m.ys), axis=-1)
    ik = ik_position(p, grid[m.reach])  # one batch: no reachable point fails
    assert np.all(np.isfinite(ik.theta))
    assert np.all(np.isfinite(m.measures.lci[m.reach])) and np.all(np.isnan(m.measures.lci[~m.reach]))
    outside = grid[~m.reach]
    for q in outside:
        with pytest.raises(UnreachableError):
            ik_position(p, q)
    assert 5000 < m.reach.sum() < m.reach.size  # the grid spans both sides of the boundary


def _fd_J24(p, q, h=1e-7):
    J = np.empty((2, 2))
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        up, down = ik_position(p, q + dq).theta, ik_position(p, q - dq).theta
        J[:, j] = (np.unwrap(np.stack((down, up)), axis=0)[1] - down)[[0, 2]] / (2 * h)
    return J


@pytest.mark.parametrize('p', [P, flipped_branch(P)], ids=['diamond_mode', 'elbows_flipped'])
def test_conditioning_against_a_finite_difference_jacobian(p, wmap):
    rng = np.random.default_rng(23)
    grid = np.stack(np.meshgrid(wmap.xs, wmap.ys), axis=-1)[wmap.reach]
    q = grid[rng.choice(len(grid), 200, replace=False)]
    measures = conditioning(p, q)
    for k in range(len(q)):
        J = _fd_J24(p, q[k])
        sv = np.linalg.svd(J, compute_uv=False)
        assert measures.lci[k] == pytest.approx(sv[-1] / sv[0], rel=1e-5, abs=1e-7)
        # J24 = B⁻¹ A: A = [e(θ3)ᵀ; e(θ5)ᵀ] (parallel), B = diag(x2 Δ_L, x4 Δ_R) (serial)
        th = ik_position(p, q[k]).theta
        A = np.array([[np.cos(th[1]), np.sin(th[1])], [np.cos(th[3]), np.sin(th[3])]])
        B = np.diag([p.x2 * np.sin(th[1] - th[0]), p.x4 * np.sin(th[3] - th[2])])
        np.testing.assert_allclose(np.linalg.solve(B, A), J, rtol=1e-5, atol=1e-5)
        sa = np.linalg.svd(A, compute_uv=False)
        assert measures.parallel[k] == pytest.approx(sa[-1] / sa[0], rel=1e-9, abs=1e-12)


def test_measures_vanish_at_the_singularities():
    """Serial: a loop stretched (the reach boundary); parallel: distal bars parallel."""
    y = -0.30
    x_edge = np.sqrt((P.x2 + P.x3) ** 2 - (y + P.y6 + P.yp) ** 2) - P.x1 + P.x6  # left loop stretched
    near = conditioning(P, np.array([[x_edge - 1e-9, y]]))
    assert near.serial[0] < 1e-3 and near.lci[0] < 1e-3
    # type II (distal bars parallel): inside the reach of the flipped-elbow branch only (the diamond
    # mode's smallest parallel measure is 0.087, at the lowest point of the reach)
    flipped = flipped_branch(P)
    m = workspace_map(flipped)
    par = np.nan_to_num(m.measures.parallel, nan=np.inf)
    iy, ix = np.unravel_index(np.argmin(par), par.shape)
    th = ik_position(flipped, np.array([m.xs[ix], m.ys[iy]])).theta
    assert abs(np.sin(th[3] - th[1])) < 1e-3
    assert par[iy, ix] < 1e-3 and m.measures.lci[iy, ix] < 1e-3
    assert np.nanmin(workspace_map(P).measures.parallel) > 0.08


def test_largest_rectangle_equals_brute_force():
    rng = np.random.default_rng(5)
    for _ in range(30):
        ok = rng.random((9, 11)) < 0.8
        best = 0
        for i0 in range(9):
            for i1 in range(i0 + 1, 9):
                for j0 in range(11):
                    for j1 in range(j0 + 1, 11):
                        if ok[i0:i1 + 1, j0:j1 + 1].all():
                            best = max(best, (i1 - i0) * (j1 - j0))
        found = largest_rectangle(ok)
        if best == 0:
            assert found is None
            continue
        i0, i1, j0, j1 = found
        assert ok[i0:i1 + 1, j0:j1 + 1].all() and (i1 - i0) * (j1 - j0) == best


def test_working_rectangle_keeps_its_bound_on_a_finer_grid(wmap):
    rect = working_rectangle(wmap, DEFAULT_MIN_LCI)
    xs, ys = np.linspace(rect.x_min, rect.x_max, 393), np.linspace(rect.y_min, rect.y_max, 149)  # 1 mm
    fine = conditioning(P, np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2))
    assert fine.lci.min() >= DEFAULT_MIN_LCI - 2e-3  # the bound holds between the 2 mm map points too
    assert rect.width > 0.3 and rect.height > 0.1  # measured: 392 x 148 mm (docs/decisions)
    with pytest.raises(ParameterError, match=r'min_lci: expected in \(0, 1\)'):
        working_rectangle(wmap, 1.5)
    with pytest.raises(ParameterError, match=r'min_lci = 0\.9: no working rectangle'):
        working_rectangle(wmap, 0.9)


def test_check_path_names_the_first_point_outside():
    rect = Rectangle(-0.1, 0.1, -0.3, -0.2)
    t = np.linspace(0.0, 1.0, 11)
    q = np.stack((np.linspace(-0.05, 0.15, 11), np.full(11, -0.25)), -1)
    check_path(rect, q[:7], t[:7])  # inside up to x = 0.07
    with pytest.raises(ParameterError, match=r'path leaves the working region at point 8 \(t = 0\.8 s\): '
                                             r'\(x, y\) = \(0\.11, -0\.25\) m, outside x in \[-0\.1, 0\.1\] m'):
        check_path(rect, q, t)
