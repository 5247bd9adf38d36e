"""Unmodelled bumps: seeded, bounded, C² (derivatives against central differences), flat start,
independent of the window they are built over; bad settings named."""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core.plant import Roughness, bump_field

ROUGH = Roughness(amplitude=0.01, wavelength=0.3, seed=5)


def _points(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.stack([rng.uniform(-1.0, 3.0, n), rng.uniform(-0.8, 0.8, n)], axis=-1)


def test_bumps_are_bounded_seeded_and_use_their_amplitude():
    field = bump_field(ROUGH, (-1.0, 3.0), (-0.8, 0.8))
    xy = _points(50_000)
    b, _, _ = field.evaluate(xy)
    assert np.abs(b).max() <= 0.01
    assert np.abs(b).max() > 0.008
    again, _, _ = bump_field(ROUGH, (-1.0, 3.0), (-0.8, 0.8)).evaluate(xy[:100])
    np.testing.assert_array_equal(again, b[:100])
    other, _, _ = bump_field(Roughness(amplitude=0.01, wavelength=0.3, seed=6), (-1.0, 3.0), (-0.8, 0.8)).evaluate(
        xy[:100])
    assert np.abs(other - b[:100]).max() > 1e-3


def test_bumps_do_not_depend_on_the_window():
    xy = _points(200) * 0.5
    a, ga, ha = bump_field(ROUGH, (-1.0, 3.0), (-0.8, 0.8)).evaluate(xy)
    b, gb, hb = bump_field(ROUGH, (-0.6, 1.6), (-0.5, 0.5)).evaluate(xy)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ga, gb)
    np.testing.assert_array_equal(ha, hb)


def test_slope_and_curvature_match_central_differences():
    field = bump_field(ROUGH, (-1.0, 3.0), (-0.8, 0.8))
    xy = _points(300, seed=2)
    _, g, H = field.evaluate(xy)
    eps = 1e-6
    for axis in range(2):
        e = np.zeros(2)
        e[axis] = eps
        bp, gp, _ = field.evaluate(xy + e)
        bm, gm, _ = field.evaluate(xy - e)
        np.testing.assert_allclose((bp - bm) / (2 * eps), g[:, axis], rtol=0, atol=1e-7)
        np.testing.assert_allclose((gp - gm) / (2 * eps), H[:, :, axis], rtol=0, atol=1e-5)
    np.testing.assert_array_equal(H[:, 0, 1], H[:, 1, 0])


def test_c2_across_lattice_lines():
    """Height, slope and curvature are continuous where the cells meet (the fade's w', w'' vanish)."""
    field = bump_field(ROUGH, (-1.0, 3.0), (-0.8, 0.8))
    x = 0.3 * np.arange(-2, 9)
    y = np.linspace(-0.7, 0.7, 11)
    X, Y = np.meshgrid(x, y)
    edge = np.stack([X, Y], axis=-1)
    for d in (np.array([1e-9, 0.0]), np.array([0.0, 1e-9])):
        lo, glo, hlo = field.evaluate(edge - d)
        hi, ghi, hhi = field.evaluate(edge + d)
        np.testing.assert_allclose(lo, hi, rtol=0, atol=1e-9)
        np.testing.assert_allclose(glo, ghi, rtol=0, atol=1e-7)
        np.testing.assert_allclose(hlo, hhi, rtol=0, atol=1e-5)


def test_quiet_cells_are_flat():
    feet = np.array([[0.06, 0.37], [-0.12, -0.28], [0.18, 0.28]])
    field = bump_field(ROUGH, (-1.0, 3.0), (-0.8, 0.8), quiet=feet)
    b, g, _ = field.evaluate(feet + 1e-3)
    np.testing.assert_array_equal(b, 0.0)
    np.testing.assert_array_equal(g, 0.0)
    rough = bump_field(Roughness(amplitude=0.01, wavelength=0.3, seed=5, flat_start=False), (-1.0, 3.0), (-0.8, 0.8),
                       quiet=feet)
    assert np.abs(rough.evaluate(feet)[0]).max() > 0.0


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'amplitude': 0.0, 'wavelength': 0.3}, r'roughness amplitude: expected a finite number > 0 m, got 0\.0'),
    ({'amplitude': 0.01, 'wavelength': 0.01}, r'roughness wavelength: expected a finite number >= 0\.02 m'),
    ({'amplitude': 0.2, 'wavelength': 0.3}, r'amplitude 0\.2 m is more than half the wavelength 0\.3 m'),
    ({'amplitude': 0.01, 'wavelength': 0.3, 'seed': -1}, r'roughness seed: expected an integer >= 0, got -1'),
])
def test_bad_roughness_is_named(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        Roughness(**kwargs)
