"""The whole-body balance controller of the octopod: one call per tick, plan + measurement → drives.

Per tick (docs/octopod-balance.md) [D]:

1. the measured configuration: module poses and twists as measured, the feet where the measured
   joint angles put them (forward kinematics of the upper chain, §2.10), the five-bars closed by
   the IK of those feet (§2.2) — so the Newton–Euler system is assembled at a consistent state;
2. desired accelerations (:mod:`.task`): ν_d = the plan's (a₁, α₁, α₂) + PD on the measured pose
   and twist errors; swing feet: the plan's acceleration + PD on their world path;
3. the joint rates and accelerations those imply (stance feet at rest, §2.3–2.4), the bodies'
   kinematics (§3.2) and the Newton–Euler system (§3.3) at the measured state;
4. the balance QP (:mod:`.wbc`): the contact QP at ν_d, or at the closest feasible ν — its 24
   torques are the drives' feedforward τ_ff;
5. the drives' targets for their low-gain joint PD: swing legs re-solved at the measured module
   poses towards their planned world foot targets (:func:`.swing.swing_pose_targets`), stance
   legs at the IK of their measured feet from the planned module poses (the plan's angles while
   the feet are at their footholds); target rates the plan's.

Which feet are stance feet is decided by the touchdown rules (:mod:`.landing`): the QP's stance
set is the feet the plant reports down that the plan has in stance or landing; a foot down stays
where it landed (see 5.; an early foot's target rates zero), a late foot keeps descending
along the ground normal to a bound (docs/decisions/terrain-touchdown-rules.md).

The result is a function of the tick's inputs only (no state is kept between ticks: the IK of a
swing target is unwrapped next to the plan's own angles of that tick), so a node calling
:meth:`BalanceController.step` per stamped tick records the same bits as the library loop.

# code      meaning                                                        unit   shape
# tau_ff    feedforward torques of the 24 drives (θ2, θ6, θ19 per leg)       N m    (24,)
# q_ref     joint targets of the drives' PD                                 rad    (24,)
# qd_ref    target rates                                                    rad/s  (24,)
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import BranchJumpError, ClosedChainError, SingularityError, UnreachableError
from closed_chain_sim.core.trig import wrap
from closed_chain_sim.core.types import F64

from ..dynamics.newton_euler import NEBlocks, NERhs, assemble_blocks, assemble_rhs
from ..kinematics.body import BodyKinematics, body_kinematics, body_kinematics_from_joints
from ..kinematics.frames import ModuleAccel, ModuleState, ModuleTwist
from ..kinematics.ik import LegIK, leg_ik
from ..kinematics.rates import leg_rates_accelerations
from ..model import OctopodModel, as_model
from ..params import ACTUATED_INDEX, OctopodParams
from .config import BalanceConfig
from .fast_ik import controller_ik
from .fast_kinematics import assembly_kinematics
from .fast_rates import controller_rates
from .landing import ContactSet, TouchdownRules, contact_set
from .measured import measured_feet
from .reference import MeasuredState, Reference, check_measured
from .swing import swing_pose_targets
from .task import desired_nu, module_accel, relaxation_weights, swing_acceleration
from .wbc import QPCache, solve_balance_qp

__all__ = ['BalanceController', 'ControlError', 'ControlOutput']

_FOOT = 6  # index of the foot tip in BodyKinematics.points


class ControlError(ClosedChainError, ValueError):
    """The controller cannot act on this tick (the measured state is outside the legs' reach or
    singular, e.g. after a fall); the message names the tick."""


class ControlOutput(NamedTuple):
    """The controller's answer for one tick.

    Attributes:
        t_ns: the tick [ns].
        tau_ff, q_ref, qd_ref: (24,) the drives' command (feedforward torque, PD target, target rate).
        status: ``'ok'``, ``'relaxed'`` or ``'infeasible'`` (:data:`~.wbc.STATUSES`).
        nu_desired: (9,) ν_d = (a₁, α₁, α₂) asked by the task PD [m/s², rad/s²].
        delta_nu: (9,) what the QP gave up of it (0 unless relaxed).
        F07: (8, 3) the planned ground → foot forces of the solution [N].
        active: (8,) stance feet at the edge of their friction cone in the solution.
        fallback: (8,) swing legs whose target was out of reach from the measured pose (plan's angles sent).
        message: '' when 'ok' and every late foot above its bound, else what was relaxed or
            infeasible and which late feet are at their bound, naming the tick.
        feet: the touchdown rules' :class:`~.landing.ContactSet` of the tick (the QP's stance set,
            early, late and bottomed feet, the foot targets).
    """

    t_ns: int
    tau_ff: F64
    q_ref: F64
    qd_ref: F64
    status: str
    nu_desired: F64
    delta_nu: F64
    F07: F64
    active: NDArray[np.bool_]
    fallback: NDArray[np.bool_]
    message: str
    feet: ContactSet


class BalanceController:
    """Whole-body balance controller (module docstring).

    Args:
        model: the robot model (or its description) the controller believes in.
        config: gains, contact conditions and limits (default :class:`BalanceConfig`).
        fast: the fast paths (:mod:`.measured`, :mod:`.fast_ik`, :mod:`.fast_rates`,
            :mod:`.fast_kinematics`, :mod:`.fast_qp`, :mod:`~octopod_ros.core.dynamics.reduced_cache`;
            docs/octopod-balance.md "Cost of a tick");
            False: the readable forms they are tested equal to (the reference, for tests and benches).
        rules: the touchdown rules (default :class:`~.landing.TouchdownRules`).
    """

    def __init__(self, model: OctopodModel | OctopodParams, config: BalanceConfig | None = None,
                 rules: TouchdownRules | None = None, *, fast: bool = True) -> None:
        self.model = as_model(model)
        self.config = BalanceConfig() if config is None else config
        self.rules = TouchdownRules() if rules is None else rules
        self.contact = self.config.contact_model()
        self.weights = relaxation_weights(self.config)
        self.fast = fast
        self._qp_cache = QPCache() if fast else None  # the QP's fast paths and structure per stance pattern
        self._unsensed = dataclasses.replace(self.rules, sensed=False)  # the rules without a contact report

    def step(self, ref: Reference, measured: MeasuredState) -> ControlOutput:
        """The drives' command of tick ``ref.t_ns`` from the plan's tick and the measured state.

        Raises:
            ShapeError: a measured field of the wrong shape or not finite.
            ControlError: the measured configuration cannot be solved (out of reach, singular);
                names the tick.
        """
        meas = check_measured(measured)
        where = f't = {ref.t_ns * 1e-9:.3f} s'
        try:
            return self._step(ref, meas, where)
        except (UnreachableError, SingularityError, BranchJumpError) as err:
            msg = f'balance controller at {where}: the measured state cannot be solved: {err}'
            raise ControlError(msg) from err

    def _step(self, ref: Reference, meas: MeasuredState, where: str) -> ControlOutput:
        model, cfg = self.model, self.config
        ms, tw = ModuleState(x_c=meas.x, R=meas.R), ModuleTwist(v_c=meas.v, omega=meas.omega)
        # 1. the measured feet and their velocities, then the loops closed at those feet
        feet, feet_v = self._feet(ms, tw, meas)
        cs, task = self._contact_set(ref, meas, feet)
        stance = cs.stance
        ik, swing_theta, fallback, held = self._configuration(ms, feet, task, stance, cs.support)
        foot_vel = np.where(stance[:, None], 0.0, feet_v)
        foot_acc = swing_acceleration(task, feet, feet_v, cfg)
        # 2.-3. ν_d, its joint motion and the Newton–Euler system at the measured state
        nu_d = desired_nu(ref, meas, cfg)
        acc = module_accel(nu_d, meas.R, meas.omega, model.params.r_s)
        blocks = assemble_blocks(model, self._bodies(ms, ik, tw, foot_vel, acc, foot_acc), stance, check=not self.fast)
        normals = np.asarray(ref.normals, dtype=np.float64)
        # 4. the balance QP; the nine more right-hand sides (ν_d + e_k) only when ν_d is infeasible
        res = solve_balance_qp(blocks, normals, self.contact, tau_max=cfg.tau_max, cache=self._qp_cache)
        if res.status != 'ok':
            nus = nu_d + np.eye(9)
            acc_k = module_accel(nus, meas.R, meas.omega, model.params.r_s)
            kin_k = self._bodies(_stack(ms, 9), _stack(ik, 9), _stack(tw, 9), _repeat(foot_vel, 9), acc_k,
                                 _repeat(foot_acc, 9))
            rhs = assemble_rhs(model, kin_k)
            res = solve_balance_qp(blocks, normals, self.contact, tau_max=cfg.tau_max,
                                   rhs_nu=[NERhs(rhs.b_mod[k], rhs.b_leg[k]) for k in range(9)], weights=self.weights,
                                   cache=self._qp_cache)
        # 5. the drives' targets: swing legs from the measured body, stance legs the plan's body
        #    over the feet where they are (a foot down early or late is not pulled to its planned
        #    foothold), an early foot's target rates zero
        theta_ref = np.where(stance[:, None], held, swing_theta)
        qd_ref = np.where(cs.early[:, None], 0.0, ref.theta_dot)
        notes = [] if res.status == 'ok' else [f'{res.status}: {res.message}']
        if cs.bottomed.any():
            notes.append(f'legs {(np.flatnonzero(cs.bottomed) + 1).tolist()} not down '
                         f'{self.rules.descent_bound * 1e3:g} mm below their planned footholds')
        message = f'balance controller at {where}: ' + '; '.join(notes) if notes else ''
        return ControlOutput(
            t_ns=int(ref.t_ns), tau_ff=res.solution.tau.reshape(24),
            q_ref=theta_ref[:, ACTUATED_INDEX].reshape(24), qd_ref=qd_ref[:, ACTUATED_INDEX].reshape(24),
            status=res.status, nu_desired=nu_d, delta_nu=res.delta_nu, F07=res.solution.F07, active=res.active,
            fallback=fallback, message=message, feet=cs)

    def system(self, ref: Reference, measured: MeasuredState, nu: F64) -> NEBlocks:
        """The Newton–Euler system (§3.3) at the measured state for the module motion ν (9,): what
        :meth:`step` solves (for verification; the swing feet move as the task asks).

        Raises:
            ShapeError, ControlError: as :meth:`step`.
        """
        meas = check_measured(measured)
        ms, tw = ModuleState(x_c=meas.x, R=meas.R), ModuleTwist(v_c=meas.v, omega=meas.omega)
        feet, feet_v = self._feet(ms, tw, meas)
        cs, task = self._contact_set(ref, meas, feet)
        stance = cs.stance
        try:
            ik = self._configuration(ms, feet, task, stance, cs.support)[0]
            acc = module_accel(np.asarray(nu, dtype=np.float64), meas.R, meas.omega, self.model.params.r_s)
            kin = self._bodies(ms, ik, tw, np.where(stance[:, None], 0.0, feet_v), acc,
                               swing_acceleration(task, feet, feet_v, self.config))
        except (UnreachableError, SingularityError, BranchJumpError) as err:
            msg = f'balance controller at t = {ref.t_ns * 1e-9:.3f} s: the measured state cannot be solved: {err}'
            raise ControlError(msg) from err
        return assemble_blocks(self.model, kin, stance)

    def _contact_set(self, ref: Reference, meas: MeasuredState, feet: F64) -> tuple[ContactSet, Reference]:
        """The touchdown rules' feet of the tick and the reference the tasks follow (its stance set
        and foot targets replaced by the rules'); no contact report: the plan's stance and targets."""
        planned = np.asarray(ref.stance, dtype=bool)
        down = planned if meas.contact is None else meas.contact
        rules = self.rules if meas.contact is not None else self._unsensed
        phase = np.zeros(8) if ref.swing_phase is None else ref.swing_phase  # None: no landing phase known
        cs = contact_set(planned, phase, down, feet,
                         (ref.feet_p, ref.feet_v, ref.feet_a), ref.normals, rules)
        return cs, ref._replace(stance=cs.stance, feet_p=cs.feet_p, feet_v=cs.feet_v, feet_a=cs.feet_a)

    def _feet(self, ms: ModuleState, tw: ModuleTwist, meas: MeasuredState) -> tuple[F64, F64]:
        """World positions and velocities (8, 3) of the feet the measured joint angles and rates give."""
        if self.fast:
            return measured_feet(self.model, ms, tw, meas.theta, meas.theta_dot)
        zero2, zero8 = np.zeros((2, 3)), np.zeros((8, 9))
        seen = body_kinematics_from_joints(self.model, ms, meas.theta, tw, meas.theta_dot, ModuleAccel(zero2, zero2),
                                           zero8)
        return seen.points[:, _FOOT], seen.v_points[:, _FOOT]

    def _configuration(self, ms: ModuleState, feet: F64, ref: Reference, stance: NDArray[np.bool_],
                       support: NDArray[np.bool_]) -> tuple[LegIK, F64, NDArray[np.bool_], F64]:
        """The IK of the measured feet (the configuration: loops closed at the measured feet), the
        swing legs' targets (the IK of their planned feet from the measured poses) and the stance
        legs' targets (the IK of the measured feet from the planned poses: the plan's body over the
        feet where they are; a ``support`` foot: its target ``ref.feet_p``), in one call of three
        samples; a swing target out of reach falls back to :func:`.swing.swing_pose_targets`.

        Returns:
            (LegIK of the measured configuration, (8, 9) swing targets and (8, 9) stance targets
            unwrapped next to the plan's angles, (8,) swing legs that kept the plan's angles).
        """
        model = self.model
        x3, R3, feet3 = np.empty((3, 2, 3)), np.empty((3, 2, 3, 3)), np.empty((3, 8, 3))
        x3[:2], x3[2], R3[:2], R3[2] = ms.x_c, ref.x, ms.R, ref.R
        modules = ModuleState(x_c=x3, R=R3)
        feet3[0] = feet
        feet3[1] = np.where(stance[:, None], feet, ref.feet_p)
        feet3[2] = np.where(support[:, None], ref.feet_p, feet)  # a support foot pressed to its bound point
        try:
            both = controller_ik(model, modules, feet3) if self.fast else None
            if both is None:  # the readable form, whose error names the leg out of reach
                both = leg_ik(model, modules, feet3)
        except UnreachableError as err:
            if err.index[:1] == (0,):
                raise  # the measured feet themselves (cannot happen for a tree's own FK)
            sw = swing_pose_targets(model, ms, ref.feet_p, stance, ref.theta, previous=ref.theta)
            return leg_ik(model, ms, feet), sw.theta, sw.fallback, np.asarray(ref.theta, dtype=np.float64)
        ik = LegIK._make(a[0] for a in both)
        swing, held = ref.theta + wrap(both.theta[1:] - ref.theta)  # the plan's turn of every angle
        return ik, swing, np.zeros(8, dtype=bool), held

    def _bodies(self, ms: ModuleState, ik: LegIK, tw: ModuleTwist, foot_vel: F64, acc: ModuleAccel,
                foot_acc: F64) -> BodyKinematics:
        """Joint rates and accelerations of a motion (stance feet at rest) and the bodies' kinematics the
        Newton–Euler assembly reads (θ̇15..17 are not computed, spherical=False, and not read)."""
        if self.fast:
            rates = controller_rates(self.model, ik, tw, foot_vel, acc, foot_acc)
            if rates is None:  # a singular leg: the readable form names it
                rates = leg_rates_accelerations(self.model, ik, tw, foot_vel, acc, foot_acc, spherical=False)
            return assembly_kinematics(self.model, ms, ik.theta, tw, rates.theta_dot, acc, rates.theta_ddot)
        rates = leg_rates_accelerations(self.model, ik, tw, foot_vel, acc, foot_acc, spherical=False)
        return body_kinematics(self.model, ms, ik, tw, np.nan_to_num(rates.theta_dot), acc,
                               np.nan_to_num(rates.theta_ddot))


def _repeat(value: F64, n: int) -> F64:
    """``value`` repeated along a new leading axis of length n (a read-only view)."""
    return np.broadcast_to(np.asarray(value), (n, *np.shape(value)))


_Record = TypeVar('_Record', LegIK, ModuleState, ModuleTwist)


def _stack(record: _Record, n: int) -> _Record:
    """A record's arrays repeated along a new leading axis of length n (read-only views, no copies)."""
    values = [_repeat(v, n) for v in cast(tuple[F64, ...], record)]
    return type(record)._make(values)
