"""Cross product, S(r) and rotations of vector stacks (closed_chain_sim.core.spatial)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from closed_chain_sim.core.spatial import cross, rotate, rotate_back, skew

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
shapes = st.sampled_from([(3,), (8, 3), (2, 5, 3)])


def rotations(seed: int, shape: tuple[int, ...]) -> np.ndarray:
    """Seeded rotation matrices (QR of Gaussian matrices, det +1)."""
    rng = np.random.default_rng(seed)
    Q, Rr = np.linalg.qr(rng.normal(size=(*shape, 3, 3)))
    Q = Q * np.sign(np.diagonal(Rr, axis1=-2, axis2=-1))[..., None, :]
    out: np.ndarray = np.where(np.linalg.det(Q)[..., None, None] < 0, -Q, Q)
    return out


@given(data=st.data(), shape=shapes)
def test_cross_is_numpy_cross_bit_for_bit(data: st.DataObject, shape: tuple[int, ...]) -> None:
    a = data.draw(arrays(np.float64, shape, elements=finite))
    b = data.draw(arrays(np.float64, shape, elements=finite))
    np.testing.assert_array_equal(cross(a, b), np.cross(a, b))


def test_cross_broadcasts_and_is_anticommutative() -> None:
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(4, 1, 3)), rng.normal(size=(5, 3))
    c = cross(a, b)
    assert c.shape == (4, 5, 3)
    np.testing.assert_array_equal(c, -cross(b, a))
    np.testing.assert_allclose(np.einsum('...i,...i->...', c, a), 0.0, atol=1e-14)
    np.testing.assert_array_equal(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0])


@given(data=st.data(), shape=shapes)
def test_skew_is_the_cross_product_matrix(data: st.DataObject, shape: tuple[int, ...]) -> None:
    r = data.draw(arrays(np.float64, shape, elements=finite))
    v = data.draw(arrays(np.float64, shape, elements=finite))
    S = skew(r)
    assert S.shape == (*shape[:-1], 3, 3)
    np.testing.assert_array_equal(S, -np.swapaxes(S, -1, -2))
    np.testing.assert_allclose((S @ v[..., None])[..., 0], np.cross(r, v), rtol=1e-12, atol=1e-9)


def test_rotations_against_matmul_and_each_other() -> None:
    R = rotations(3, (8, 5))
    x = np.random.default_rng(4).normal(size=(8, 5, 3))
    np.testing.assert_allclose(rotate(R, x), (R @ x[..., None])[..., 0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(rotate_back(R, x), (np.swapaxes(R, -1, -2) @ x[..., None])[..., 0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(rotate_back(R, rotate(R, x)), x, rtol=0, atol=1e-14)
    # one rotation applied to a stack of vectors broadcasts
    assert rotate(R[0, 0], x).shape == (8, 5, 3)
