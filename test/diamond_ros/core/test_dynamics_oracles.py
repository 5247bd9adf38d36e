"""The project's inverse dynamics against independent engines (Pinocchio, MuJoCo, sympy).

Tolerance 1e-9 N·m on the torques; measured agreement is ~1e-14 (see
docs/decisions/diamond-dynamics-oracles.md).  The loop-closed oracles (Pinocchio 'loops', MuJoCo) are
compared on T1 only farther than FLAT_MARGIN from a flat parallelogram (environment.md
"conditioning trap"); the 'mimic' Pinocchio model and sympy are compared at every instant.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from diamond_ros.core.dynamics import gravity, inverse_dynamics, mass_matrix, velocity_term
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.trajectory import semi_ellipse

TOL = 1e-9  # N·m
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
    from .oracles.pinocchio_diamond import PinocchioDiamond

    return {(k, aux): PinocchioDiamond(p, aux) for k, p in VARIANTS.items() for aux in ('mimic', 'loops')}


@pytest.fixture(scope='module')
def mj_oracles():
    pytest.importorskip('mujoco')
    from .oracles.mujoco_diamond import MujocoDiamond

    return {k: MujocoDiamond(p) for k, p in VARIANTS.items()}


@pytest.fixture(scope='module')
def sympy_oracle():
    pytest.importorskip('sympy')
    from .oracles.sympy_diamond import SympyDiamond

    return SympyDiamond()


def _flat_ok(p, r):
    from .oracles import chain_state, flat_distance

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
    """T equal; V equal up to the constant of the auxiliary offsets (docs/decisions/diamond-drawing-offsets.md), the
    same at every q."""
    from diamond_ros.core.dynamics import kinetic_energy, potential_energy

    p = VARIANTS['payload_F_e']
    r = _samples('T1', 'right_to_left', 41)
    T_ref, V_ref = sympy_oracle.energies(p, r.q, r.qd)
    np.testing.assert_allclose(kinetic_energy(p, r.q, r.qd), T_ref, rtol=1e-12, atol=1e-15)
    dV = potential_energy(p, r.q) - V_ref
    assert np.ptp(dV) < 1e-14
    assert abs(dV[0]) > 1e-4  # the oracle's aux offsets are non-zero: the constant is really there


# the printed thesis forms, emulated through equivalent parameters of the corrected model:
# P_B3 = N3ᵀN3, P_B5 = N5ᵀN5 add (I_G3 + I_G7) b2 b2ᵀ and I_G5 b4 b4ᵀ; P_C8 without m8 adds (1 − m8) x2² b2 b2ᵀ
PRINTED = {
    'P_B3_P_B5': (dataclasses.replace(APPENDIX_B, Ig2=APPENDIX_B.Ig2 + APPENDIX_B.Ig3 + APPENDIX_B.Ig7,
                                      Ig4=APPENDIX_B.Ig4 + APPENDIX_B.Ig5), {'T1': 0.148, 'T2': 0.010}),
    'P_C8_without_m8': (dataclasses.replace(APPENDIX_B, Ig2=APPENDIX_B.Ig2 + (1.0 - APPENDIX_B.m8) * APPENDIX_B.x2**2),
                        {'T1': 0.758, 'T2': 0.053}),
}


@pytest.mark.parametrize('typo', sorted(PRINTED))
@pytest.mark.parametrize('tset', ['T1', 'T2'])
def test_oracle_rejects_printed_thesis_forms_by_the_spec_amounts(pin_oracles, tset, typo):
    """docs/decisions/diamond-dynamics-model.md [C], diamond-reference-values.md [D]: the printed forms change τ by
    0.010/0.148 (P_B) and
    0.053/0.758 N·m (P_C8) on T2/T1."""
    p_typo, expected = PRINTED[typo]
    r = _samples(tset, 'right_to_left', 301)
    ref = pin_oracles['appendix_b', 'mimic'].inverse_dynamics(r.q, r.qd, r.qdd)
    err = np.abs(inverse_dynamics(p_typo, r.q, r.qd, r.qdd) - ref).max()
    assert err == pytest.approx(expected[tset], abs=5e-4)


def test_random_states_off_trajectory(pin_oracles, sympy_oracle):
    """Seeded random (q, q̇, q̈) over a well-conditioned box, large rates: Pinocchio and sympy."""
    rng = np.random.default_rng(7)
    n = 60
    q = np.stack([rng.uniform(-0.2, 0.2, n), rng.uniform(-0.36, -0.2, n)], -1)
    qd, qdd = rng.normal(0, 1.0, (n, 2)), rng.normal(0, 10.0, (n, 2))
    p = VARIANTS['payload_F_e']
    ours = inverse_dynamics(p, q, qd, qdd)
    np.testing.assert_allclose(ours, pin_oracles['payload_F_e', 'mimic'].inverse_dynamics(q, qd, qdd), rtol=0, atol=TOL)
    np.testing.assert_allclose(ours, sympy_oracle.inverse_dynamics(p, q, qd, qdd), rtol=0, atol=TOL)
