"""sympy oracle: a symbolic Lagrangian in redundant coordinates with loop constraints.

Coordinates z = (θ2, θ3, θ4, θ5, x, y). Every body's CG position is written from the geometry
(García Gálvez (2008) §3.3 (T3.1)–(T3.3), §4.3 (T4.8)–(T4.22): bars 7, 9 parallel to 3, 2; body 8
translating with the left elbow; body 6 translating with the tool point; a payload as a point mass at
the tool point), the Lagrangian L = Σ ½ m |v_G|² + ½ I ω² − g Σ m y_G is differentiated symbolically,

    E_j(z, ż, z̈) = d/dt ∂L/∂ż_j − ∂L/∂z_j,

and the two vector loops c(z) = 0 (T3.3), (T3.14) enter with Lagrange multipliers:

    E = B τ + F_ext + Aᵀ λ,   A = ∂c/∂z,  B = [e_θ2, e_θ4],  F_ext = [0, 0, 0, 0, F_e],

solved for (τ, λ) as one 6×6 linear system per sample. Bar rates and accelerations come from the
constraints as well (A ż = 0, A z̈ + Ȧ ż = 0); only the joint *positions* are taken from the shared
oracle kinematics (circle intersection). Nothing here uses N3, N5, J24 or the lumped inertias of
the library.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy as sp

from . import F64, aux_vectors, body_inertias, chain_state

_LENGTHS = ('x1', 'x2', 'x2g', 'x3', 'x3g', 'x4', 'x4g', 'x5', 'x5g', 'x6', 'y6', 'yp')
_MASSES = ('m2', 'm3', 'm4', 'm5', 'm6', 'm7', 'm8', 'm9', 'mp')
_INERTIAS = ('I2', 'I3', 'I4', 'I5', 'I7', 'I9')
_PARAMS = (*_LENGTHS, *_MASSES, *_INERTIAS, 'g')


class SympyDiamond:
    """Symbolic model, lambdified once (a few seconds); methods evaluate it for a DiamondParams."""

    def __init__(self) -> None:
        z = sp.symbols('th2 th3 th4 th5 x y', real=True)
        zd = sp.symbols('th2d th3d th4d th5d xd yd', real=True)
        zdd = sp.symbols('th2dd th3dd th4dd th5dd xdd ydd', real=True)
        P = {n: sp.Symbol(n, real=True) for n in _PARAMS}
        th2, th3, th4, th5, x, y = z
        R0, R8p, RG8p = (sp.Matrix([sp.nsimplify(float(c)) for c in v]) for v in aux_vectors())
        e = lambda t: sp.Matrix([sp.cos(t), sp.sin(t)])  # noqa: E731
        O2, O4 = sp.Matrix([-P['x1'], 0]), sp.Matrix([P['x1'], 0])
        EL = O2 + P['x2'] * e(th2)
        # (mass, CG position, inertia, absolute angle) per body; García Gálvez (2008) (T4.8)–(T4.22),
        # (T4.11) corrected [C]
        bodies = [
            (P['m2'], O2 + P['x2g'] * e(th2), P['I2'], th2),
            (P['m3'], EL + P['x3g'] * e(th3), P['I3'], th3),
            (P['m4'], O4 + P['x4g'] * e(th4), P['I4'], th4),
            (P['m5'], O4 + P['x4'] * e(th4) + P['x5g'] * e(th5), P['I5'], th5),
            (P['m6'], sp.Matrix([x, y + P['yp']]), 0, 0),
            (P['mp'], sp.Matrix([x, y]), 0, 0),
            (P['m7'], EL + R8p + P['x3g'] * e(th3), P['I7'], th3),
            (P['m8'], EL + RG8p, 0, 0),
            (P['m9'], O2 + R0 + P['x2g'] * e(th2), P['I9'], th2),
        ]
        zv, zdv = sp.Matrix(z), sp.Matrix(zd)
        T = 0
        V = 0
        for m, R, I, ang in bodies:
            v = R.jacobian(zv) * zdv
            w = (sp.Matrix([ang]).jacobian(zv) * zdv)[0] if ang != 0 else 0
            T += sp.Rational(1, 2) * m * (v.T * v)[0] + sp.Rational(1, 2) * I * w**2
            V += P['g'] * m * R[1]
        L = T - V
        dL_dzd = sp.Matrix([sp.diff(L, s) for s in zd])
        Mz = dL_dzd.jacobian(zdv)  # symmetric mass matrix in z
        E = Mz * sp.Matrix(zdd) + dL_dzd.jacobian(zv) * zdv - sp.Matrix([sp.diff(L, s) for s in z])
        dV = sp.Matrix([sp.diff(V, s) for s in z])
        # loop equations (T3.3), (T3.14): O + bars = P3, P5
        c = sp.Matrix([
            -P['x1'] + P['x2'] * sp.cos(th2) + P['x3'] * sp.cos(th3) - (x - P['x6']),
            P['x2'] * sp.sin(th2) + P['x3'] * sp.sin(th3) - (y + P['y6'] + P['yp']),
            P['x1'] + P['x4'] * sp.cos(th4) + P['x5'] * sp.cos(th5) - (x + P['x6']),
            P['x4'] * sp.sin(th4) + P['x5'] * sp.sin(th5) - (y + P['y6'] + P['yp']),
        ])
        A = c.jacobian(zv)
        Adot_zd = (A * zdv).jacobian(zv) * zdv
        args = (z, zd, zdd, [P[n] for n in _PARAMS])
        self._E = sp.lambdify(args, E, 'numpy', cse=True)
        self._Mz = sp.lambdify(args, Mz, 'numpy', cse=True)
        self._dV = sp.lambdify(args, dV, 'numpy', cse=True)
        self._A = sp.lambdify(args, A, 'numpy', cse=True)
        self._Adot_zd = sp.lambdify(args, Adot_zd, 'numpy', cse=True)
        self._T = sp.lambdify(args, T, 'numpy', cse=True)
        self._V = sp.lambdify(args, V, 'numpy', cse=True)

    @staticmethod
    def _param_values(p: Any) -> list[float]:
        I = body_inertias(p)
        vals = {n: getattr(p, n) for n in (*_LENGTHS, 'm2', 'm3', 'm4', 'm5', 'm6', 'm7', 'm8', 'm9', 'g')}
        vals['mp'] = p.payload_mass
        vals |= {f'I{k}': I[k] for k in (2, 3, 4, 5, 7, 9)}
        return [float(vals[n]) for n in _PARAMS]

    def _states(self, p: Any, q: F64, qd: F64, qdd: F64):
        """Yield (z, ż, z̈, T, pv) per sample; rates from the constraints, T = ∂z/∂q (6×2)."""
        q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, qd, qdd))
        q, qd, qdd = np.broadcast_arrays(q, qd, qdd)
        th = chain_state(p, q, np.zeros_like(q), np.zeros_like(q)).th
        pv = self._param_values(p)
        zero6 = np.zeros(6)
        for k in range(q.shape[0]):
            z = np.concatenate([th[k], q[k]])
            A = np.asarray(self._A(z, zero6, zero6, pv), dtype=float)
            Tm = np.vstack([-np.linalg.solve(A[:, :4], A[:, 4:]), np.eye(2)])  # A T = 0
            zd = Tm @ qd[k]
            rhs = -A[:, 4:] @ qdd[k] - np.asarray(self._Adot_zd(z, zd, zero6, pv), dtype=float).ravel()
            zdd = np.concatenate([np.linalg.solve(A[:, :4], rhs), qdd[k]])
            yield z, zd, zdd, Tm, A, pv

    def inverse_dynamics(self, p: Any, q: F64, qd: F64, qdd: F64, F_e: Any = None) -> F64:
        """τ (N, 2) from E = B τ + F_ext + Aᵀ λ (one 6×6 solve per sample)."""
        F = np.asarray(p.F_e if F_e is None else F_e, dtype=float)
        out = []
        B = np.zeros((6, 2))
        B[0, 0] = B[2, 1] = 1.0
        for z, zd, zdd, _, A, pv in self._states(p, q, qd, qdd):
            E = np.asarray(self._E(z, zd, zdd, pv), dtype=float).ravel()
            E[4:] -= F
            sol = np.linalg.solve(np.hstack([B, A.T]), E)
            out.append(sol[:2])
        return np.array(out)

    def terms(self, p: Any, q: F64, qd: F64) -> tuple[F64, F64, F64]:
        """D (N, 2, 2), K q̇ (N, 2), G (N, 2) in q: Tᵀ Mz T, Tᵀ E(q̈ = 0) − G, Tᵀ ∂V/∂z."""
        D, K, G = [], [], []
        q = np.atleast_2d(np.asarray(q, dtype=float))
        for z, zd, zdd, Tm, _, pv in self._states(p, q, qd, np.zeros_like(q)):
            Mz = np.asarray(self._Mz(z, zd, zdd, pv), dtype=float)
            g = Tm.T @ np.asarray(self._dV(z, zd, zdd, pv), dtype=float).ravel()
            E = np.asarray(self._E(z, zd, zdd, pv), dtype=float).ravel()
            D.append(Tm.T @ Mz @ Tm)
            K.append(Tm.T @ E - g)
            G.append(g)
        return np.array(D), np.array(K), np.array(G)

    def energies(self, p: Any, q: F64, qd: F64) -> tuple[F64, F64]:
        """(T, V) [J] per sample; V includes the auxiliary constants of ``oracles.aux_vectors``."""
        Ts, Vs = [], []
        q = np.atleast_2d(np.asarray(q, dtype=float))
        for z, zd, zdd, _, _, pv in self._states(p, q, qd, np.zeros_like(q)):
            Ts.append(float(self._T(z, zd, zdd, pv)))
            Vs.append(float(self._V(z, zd, zdd, pv)))
        return np.array(Ts), np.array(Vs)
