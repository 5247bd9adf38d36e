"""The project's inverse dynamics against independent engines (Pinocchio, MuJoCo, sympy).

Tolerance 1e-9 N·m on the torques (the brief); measured agreement is ~1e-14 (see
docs/decisions/diamond_dynamics.md).  The loop-closed oracles (Pinocchio 'loops', MuJoCo) are
compared on T1 only farther than FLAT_MARGIN from a flat parallelogram (environment.md
"conditioning trap"); the 'mimic' Pinocchio model and sympy are compared at every instant.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the oracles package lives next to us

from diamond_ros.core.dynamics import gravity, inverse_dynamics, mass_matrix, velocity_term  # noqa: E402
from diamond_ros.core.params import APPENDIX_B  # noqa: E402
from diamond_ros.core.trajectory import semi_ellipse  # noqa: E402

TOL = 1e-9  # N·m (brief)
FLAT_MARGIN = 1e-3  # rad; measured: 'loops'/MuJoCo errors 5e-15 at 2e-3 rad, 1e-11 at 3e-6 rad
N_SAMPLES = 121

VARIANTS = {
    'appendix_b': APPENDIX_B,
    'pivot': dataclasses.replace(APPENDIX_B, inertia_about='pivot'),
    'payload_F_e': dataclasses.replace(APPENDIX_B, payload_mass=0.25, F_e=(0.7, -1.3)),
}


def _samples(name: str, direction: str, n: int = N_SAMPLES):
    plan = semi_ellipse(name, direction)
    return plan.sample(plan.time_grid(n))


@pytest.fixture(scope='module')
def pin_oracles():
    pytest.importorskip('pinocchio')
    from oracles.pinocchio_diamond import PinocchioDiamond

    return {(k, aux): PinocchioDiamond(p, aux) for k, p in VARIANTS.items() for aux in ('mimic', 'loops')}


@pytest.fixture(scope='module')
def mj_oracles():
    pytest.importorskip('mujoco')
    from oracles.mujoco_diamond import MujocoDiamond

    return {k: MujocoDiamond(p) for k, p in VARIANTS.items()}


@pytest.fixture(scope='module')
def sympy_oracle():
    pytest.importorskip('sympy')
    from oracles.sympy_diamond import SympyDiamond

    return SympyDiamond()


def _flat_ok(p, r):
    from oracles import chain_state, flat_distance

    return flat_distance(chain_state(p, r.q, r.qd, r.qdd).th) > FLAT_MARGIN


@pytest.mark.parametrize('variant', sorted(VARIANTS))
@pytest.mark.parametrize('direction', ['right_to_left', 'left_to_right'])
@pytest.mark.parametrize('tset', ['T1', 'T2'])
def test_pinocchio_mimic_agrees_everywhere(pin_oracles, tset, direction, variant):
    p = VARIANTS[variant]
    r = _samples(tset, direction)
    ours = inverse_dynamics(p, r.q, r.qd, r.qdd)
    ref = pin_oracles[variant, 'mimic'].inverse_dynamics(r.q, r.qd, r.qdd)
    np.testing.assert_allclose(ours, ref, rtol=0, atol=TOL)


@pytest.mark.parametrize('variant', sorted(VARIANTS))
@pytest.mark.parametrize('tset', ['T1', 'T2'])
def test_pinocchio_loops_agrees_away_from_flat(pin_oracles, tset, variant):
    p = VARIANTS[variant]
    r = _samples(tset, 'right_to_left')
    ok = _flat_ok(p, r)
    assert ok.sum() >= N_SAMPLES - 3  # the margin drops at most the grid points next to the 3 instants
    ours = inverse_dynamics(p, r.q[ok], r.qd[ok], r.qdd[ok])
    ref = pin_oracles[variant, 'loops'].inverse_dynamics(r.q[ok], r.qd[ok], r.qdd[ok])
    np.testing.assert_allclose(ours, ref, rtol=0, atol=TOL)


@pytest.mark.parametrize('variant', sorted(VARIANTS))
@pytest.mark.parametrize('direction', ['right_to_left', 'left_to_right'])
@pytest.mark.parametrize('tset', ['T1', 'T2'])
def test_mujoco_agrees_away_from_flat(mj_oracles, tset, direction, variant):
    p = VARIANTS[variant]
    r = _samples(tset, direction)
    ok = _flat_ok(p, r)
    assert ok.sum() >= N_SAMPLES - 3
    ours = inverse_dynamics(p, r.q[ok], r.qd[ok], r.qdd[ok])
    ref = mj_oracles[variant].inverse_dynamics(r.q[ok], r.qd[ok], r.qdd[ok])
    np.testing.assert_allclose(ours, ref, rtol=0, atol=TOL)


def test_loop_oracles_close_near_the_flat_instants(pin_oracles, mj_oracles):
    """Right next to the T1 flat instants (environment.md) the loop-closed oracles still agree to 1e-9."""
    plan = semi_ellipse('T1')
    t = np.array([0.7967554642 + 2e-3, 1.5041313570 - 2e-3, 1.6186326611 + 2e-3])
    r = plan.sample(t)
    ours = inverse_dynamics(APPENDIX_B, r.q, r.qd, r.qdd)
    for ref in (pin_oracles['appendix_b', 'loops'], mj_oracles['appendix_b']):
        np.testing.assert_allclose(ours, ref.inverse_dynamics(r.q, r.qd, r.qdd), rtol=0, atol=TOL)


def test_oracle_models_close_their_loops(pin_oracles, mj_oracles):
    r = _samples('T1', 'right_to_left', 31)
    assert pin_oracles['appendix_b', 'loops'].closure_residual(r.q) < 1e-14
    assert pin_oracles['appendix_b', 'mimic'].closure_residual(r.q) < 1e-14
    assert mj_oracles['appendix_b'].closure_residual(r.q) < 1e-14


@pytest.mark.parametrize('variant', sorted(VARIANTS))
@pytest.mark.parametrize('tset', ['T1', 'T2'])
def test_sympy_lagrangian_agrees(sympy_oracle, tset, variant):
    p = VARIANTS[variant]
    r = _samples(tset, 'right_to_left', 61)
    ours = inverse_dynamics(p, r.q, r.qd, r.qdd)
    ref = sympy_oracle.inverse_dynamics(p, r.q, r.qd, r.qdd)
    np.testing.assert_allclose(ours, ref, rtol=0, atol=TOL)


@pytest.mark.parametrize('tset', ['T1', 'T2'])
def test_sympy_terms_agree(sympy_oracle, tset):
    """D, K q̇ and G separately (the torque test alone could hide compensating errors)."""
    p = VARIANTS['payload_F_e']
    r = _samples(tset, 'right_to_left', 41)
    D, Kqd, G = sympy_oracle.terms(p, r.q, r.qd)
    np.testing.assert_allclose(mass_matrix(p, r.q), D, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(velocity_term(p, r.q, r.qd), Kqd, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gravity(p, r.q), G, rtol=0, atol=1e-10)


def test_energies_agree_with_sympy(sympy_oracle):
    """T equal; V equal up to the constant of the auxiliary offsets (spec Q7), the same at every q."""
    from diamond_ros.core.dynamics import kinetic_energy, potential_energy

    p = VARIANTS['payload_F_e']
    r = _samples('T1', 'right_to_left', 41)
    T_ref, V_ref = sympy_oracle.energies(p, r.q, r.qd)
    np.testing.assert_allclose(kinetic_energy(p, r.q, r.qd), T_ref, rtol=1e-12, atol=1e-15)
    dV = potential_energy(p, r.q) - V_ref
    assert np.ptp(dV) < 1e-14
    assert abs(dV[0]) > 1e-4  # the oracle's aux offsets are non-zero: the constant is really there
