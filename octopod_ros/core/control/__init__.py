"""Whole-body balance control of the octopod (numpy + scipy + DAQP; no rclpy, no MuJoCo).

An extension of the thesis (Silva Rico 2009 has no controller): per tick, desired module
accelerations from the plan and the measured pose/twist error, the thesis' Newton–Euler system at
the measured state solved as a contact QP (friction cones with a margin, unilateral forces, a
least normal force, torque limits) for the 24 drive torques, swing legs placed in the world from
the measured body (docs/octopod-balance.md).

    BalanceConfig                                   gains, cones, limits          config.py
    Reference, MeasuredState, reference_at          the typed inputs of a tick    reference.py
    desired_nu, module_accel, swing_acceleration    task-space PD                 task.py
    solve_balance_qp                                 the QP at the measured state  wbc.py
    swing_pose_targets                               swing legs' joint targets     swing.py
    TouchdownRules, contact_set                      stance set from contact       landing.py
    BalanceController(model, config).step(ref, measured) -> ControlOutput          controller.py

Fast paths of a tick (``BalanceController(fast=True)``, each tested equal to its readable form):
measured.py (the measured feet), fast_ik.py (the IK), fast_rates.py (joint rates from the planar
loop closures), fast_kinematics.py (the bodies' kinematics the assembly reads), fast_qp.py (the
QP's equality-constrained optimum along the chain tree).
"""

from .config import BalanceConfig
from .controller import BalanceController, ControlError, ControlOutput
from .landing import ContactSet, TouchdownRules, contact_set
from .reference import MeasuredState, Reference, check_measured, reference_at, swing_phase
from .swing import FEEDBACKS, SwingTargets, swing_pose_targets
from .task import desired_nu, module_accel, plan_nu, rotation_vector, swing_acceleration
from .wbc import STATUSES, QPSolution, solve_balance_qp

__all__ = [
    'FEEDBACKS',
    'STATUSES',
    'BalanceConfig',
    'BalanceController',
    'ContactSet',
    'ControlError',
    'ControlOutput',
    'MeasuredState',
    'QPSolution',
    'Reference',
    'SwingTargets',
    'TouchdownRules',
    'check_measured',
    'contact_set',
    'desired_nu',
    'module_accel',
    'plan_nu',
    'reference_at',
    'rotation_vector',
    'solve_balance_qp',
    'swing_acceleration',
    'swing_phase',
    'swing_pose_targets',
]
