"""The octopod plant: MuJoCo integrates the walker under the drives' torques, one graph tick at a time.

One :meth:`OctopodPlant.step` per tick k (period ``dt_ns``, e.g. 10 ms): the plant reports its
state at t_k (sensors read before the command acts, as on a real robot), then integrates
[t_k, t_k+1] in ``rate_hz`` steps with the command of tick k held by the drives:

    τ = τ_ff + Kp (q*(t) − q) + Kd (q̇* − q̇),  q*(t) = q*_k + q̇*_k (t − t_k)  ('linear' target)

evaluated by MuJoCo at every internal step (:class:`~.settings.DriveGains`); a
:class:`~.settings.Push` adds its force at a module's CG during its window, internal step by
internal step (its start and end rounded to the step). The sample of t_k
carries the torque the drives apply at t_k and the contact forces of that instant (the first
internal step is split into ``mj_step1`` — kinematics and collisions at t_k — and ``mj_step2`` —
drive forces, constraint forces, integration — so every reported quantity belongs to t_k).

# code           meaning                                                        unit   shape
# q, qd          actuated joint angles / rates θ2, θ6, θ19 per leg (leg-major)   rad…   (24,)
# effort         torque the drives apply at t_k, τ_ff + τ_PD                     N m    (24,)
# effort_ff      its feedforward share τ_ff (0 with feedforward off)             N m    (24,)
# theta, theta_dot  all 72 joint angles / rates in IK order (θ21 from the loop,  rad…   (8, 9)
#                θ15..θ17 from the foot-link rotation, as eqs. 2.29–2.38)
# x, R, v, omega module CG poses and twists, world axes (the planned poses' point/frame)  (2, ·)
# feet           foot-tip positions                                             m      (8, 3)
# contact_force  ground → foot force, world axes (0 off the ground)             N      (8, 3)
# in_contact     the foot carries a normal force                                —      (8,)
# slip           foot-tip displacement along the ground since touchdown         m      (8,)
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ClosedChainError, ParameterError, ShapeError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape
from octopod_ros.core import (
    ACTUATED_INDEX,
    LEG_MODULE,
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    THETA15,
    THETA16,
    THETA17,
    THETA19,
    THETA21,
    ModuleState,
    OctopodParams,
    Plan,
    leg_ik,
    module_euler,
    omega_to_euler_rates,
    wrap,
)

from ..control.reference import MeasuredState
from ..kinematics.fk import foot_link_R
from ..kinematics.frames import compose_z
from .ground import Ground, plan_ground
from .model import TREE_INDEX, PlantModel, build_plant_model, tree_state
from .settings import DriveGains, PlantSettings

B8 = NDArray[np.bool_]

__all__ = ['ModulePose', 'OctopodPlant', 'PlantCommand', 'PlantSample', 'SimulationError']

_SPHERICAL = [THETA15, THETA16, THETA17]


_DIVERGED = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQPOS,
             mujoco.mjtWarning.mjWARN_BADCTRL)


class SimulationError(ClosedChainError, ValueError):
    """MuJoCo's integration diverged (MuJoCo would silently reset the state): the drive gains are
    too stiff for the internal rate, or the command is wild."""


class PlantCommand(NamedTuple):
    """The drives' command of one tick (24 actuated joints, leg-major, θ2, θ6, θ19 per leg).

    Attributes:
        tau_ff: feedforward torques τ_ff (the dynamics node's torque command) [N m].
        q_ref: position targets q* (the IK's joint angles) [rad].
        qd_ref: velocity targets q̇* (the IK's joint rates) [rad/s].
    """

    tau_ff: F64
    q_ref: F64
    qd_ref: F64


class ModulePose(NamedTuple):
    """Both module frames at one instant (world axes).

    Attributes:
        x: (2, 3) CG positions [m].
        R: (2, 3, 3) frames c1, c2.
        quat_wxyz: (2, 4) their unit quaternions, MuJoCo's (w, x, y, z) order.
    """

    x: F64
    R: F64
    quat_wxyz: F64


class PlantSample(NamedTuple):
    """The plant at one tick (fields in the module docstring's table)."""

    t_ns: int
    q: F64
    qd: F64
    effort: F64
    effort_ff: F64
    theta: F64
    theta_dot: F64
    x: F64
    R: F64
    v: F64
    omega: F64
    feet: F64
    contact_force: F64
    in_contact: B8
    slip: F64


def _planar_joints(pm: PlantModel, qpos: F64, qvel: F64) -> tuple[F64, F64]:
    """(8, 9) angles and rates in IK order of the tree's hinges and θ21 (θ15..θ17 left 0)."""
    theta = np.zeros((8, 9))
    theta_dot = np.zeros((8, 9))
    theta[:, list(TREE_INDEX)] = qpos[pm.hinge_qpos]
    theta_dot[:, list(TREE_INDEX)] = qvel[pm.hinge_dof]
    # θ21: foot-link pitch σ = θ19 + θ21 = θ6 + θ9 + θ12 (loop 2, Silva Rico 2009 eq. 2.39a)
    theta[:, THETA21] = theta[:, THETA6] + theta[:, THETA9] + theta[:, THETA12] - theta[:, THETA19]
    theta_dot[:, THETA21] = (theta_dot[:, THETA6] + theta_dot[:, THETA9] + theta_dot[:, THETA12]
                             - theta_dot[:, THETA19])
    return theta, theta_dot


def _spherical_rates(angles: F64, R12: F64, omega7: F64) -> F64:
    """θ̇15..θ̇17 from the foot link's world angular velocity: E_s q̇_s = −R_12ᵀ Ω7 (eqs. 2.29–2.38)."""
    return omega_to_euler_rates(angles, -np.einsum('...ji,...j->...i', R12, omega7))


def _vector24(value: ArrayLike, name: str) -> F64:
    arr = as_array(value, name)
    if arr.shape != (24,):
        msg = f'{name}: expected 24 values (8 legs x theta2, theta6, theta19), got shape {arr.shape}'
        raise ShapeError(msg)
    check_finite(arr, name)
    return arr


class OctopodPlant:
    """MuJoCo model + data of the walker, stepped tick by tick (deterministic: same commands,
    same samples, bit for bit).

    Args:
        model: the compiled plant model (:func:`~.model.build_plant_model`).
        modules: initial module CG poses (x_c (2, 3), R (2, 3, 3)); the robot starts at rest.
        theta: (8, 9) initial joint angles in IK order (the IK of the planned pose at t0).
        t0_ns: time of the first tick [ns].
        dt_ns: tick period [ns]; must be a whole number of internal steps (1/rate_hz).

    Raises:
        ParameterError: ``dt_ns`` not a positive multiple of the internal timestep.
        ShapeError: wrong shapes or NaN in the initial state.
    """

    def __init__(self, model: PlantModel, modules: ModuleState, theta: ArrayLike, *, t0_ns: int = 0,
                 dt_ns: int = 10_000_000) -> None:
        rate = model.settings.rate_hz
        substeps = dt_ns * rate / 1e9
        whole = abs(substeps - round(substeps)) <= 1e-9
        if isinstance(dt_ns, bool) or not isinstance(dt_ns, int) or dt_ns <= 0 or not whole:
            msg = (f'dt_ns = {dt_ns!r}: the tick must be a positive whole number of internal steps '
                   f'of 1/rate_hz = {1e9 / rate!r} ns')
            raise ParameterError(msg)
        self.pm = model
        self.substeps = round(substeps)
        self.dt_ns = dt_ns
        self.t_ns = int(t0_ns)
        theta0 = as_array(theta, 'theta')
        check_shape(theta0, (8, 9), 'theta')
        if theta0.shape != (8, 9):
            msg = f'theta: expected (8, 9) (one sample), got {theta0.shape}'
            raise ShapeError(msg)
        qpos, _, _ = tree_state(model, modules, theta0)
        self.data = mujoco.MjData(model.model)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = 0.0
        m = model.model
        self._kp = np.array([m.actuator_biasprm[a, 1] for a in model.actuator]) * -1.0
        self._kd = np.array([m.actuator_biasprm[a, 2] for a in model.actuator]) * -1.0
        self._spherical_prev = theta0[:, _SPHERICAL].copy()
        self._touchdown = np.zeros((8, 3))
        self._was_in_contact = np.zeros(8, dtype=bool)
        self._foot_of_geom = {int(g): i for i, g in enumerate(model.foot_geom)}
        self._step_ns = round(1e9 / rate)
        self._pushes = [(p.module - 1, round(p.start * 1e9), round((p.start + p.duration) * 1e9), np.array(p.force))
                        for p in model.settings.pushes]  # windows in integer ns: [start, stop)

    @classmethod
    def from_plan(cls, params: OctopodParams, plan: Plan, settings: PlantSettings | None = None,
                  gains: DriveGains | None = None, *, ground: Ground | None = None) -> OctopodPlant:
        """The plant of ``plan``: its surface as the ground (or ``ground``: e.g. with unmodelled
        bumps, :func:`~.ground.plan_ground`), at rest in the planned pose of tick 0."""
        s = PlantSettings() if settings is None else settings
        pm = build_plant_model(params, plan_ground(plan, foot_radius=s.foot_radius) if ground is None else ground,
                               s, gains)
        modules = ModuleState(x_c=plan.x[0], R=plan.R[0])
        ik = leg_ik(params, modules, plan.feet_p[0])
        return cls(pm, modules, ik.theta, t0_ns=int(plan.t_ns[0]), dt_ns=plan.config.dt_ns)

    def state(self) -> tuple[F64, F64]:
        """Copies of MuJoCo's (qpos, qvel) at the current time :attr:`t_ns`."""
        return self.data.qpos.copy(), self.data.qvel.copy()

    def module_pose(self) -> ModulePose:
        """Module CG positions, frames and their quaternions at the current time :attr:`t_ns`,
        from the generalised coordinates (what the next :meth:`step` reports as ``x``, ``R``)."""
        pm, qpos = self.pm, self.data.qpos
        quat = np.empty((2, 4))
        quat[0] = qpos[pm.free_qpos + 3:pm.free_qpos + 7]
        mujoco.mju_mulQuat(quat[1], quat[0], qpos[pm.ball_qpos:pm.ball_qpos + 4])  # R_c2 = R_c1 R_rel
        mujoco.mju_normalize4(quat[0])
        mujoco.mju_normalize4(quat[1])
        R = np.empty((2, 9))
        for j in range(2):
            mujoco.mju_quat2Mat(R[j], quat[j])
        R3 = R.reshape(2, 3, 3)
        x1 = qpos[pm.free_qpos:pm.free_qpos + 3].copy()
        joint = x1 + R3[0] @ pm.params.r_s[0]
        return ModulePose(x=np.stack([x1, joint - R3[1] @ pm.params.r_s[1]]), R=R3, quat_wxyz=quat)

    def measure(self) -> MeasuredState:
        """The state at the current time :attr:`t_ns` from the generalised coordinates alone (no
        MuJoCo call, so reading it does not change what the next :meth:`step` does): the module
        poses of :meth:`module_pose`, their twists from the free and ball joints' velocities, the
        joint angles and rates (θ15..θ17 wrapped): what a controller reads before the tick's command
        (:class:`~octopod_ros.core.control.MeasuredState`)."""
        pm, qpos, qvel = self.pm, self.data.qpos, self.data.qvel
        pose = self.module_pose()
        R1, R2 = pose.R
        w1 = R1 @ qvel[pm.free_dof + 3:pm.free_dof + 6]  # free joint: angular velocity in body axes
        w2 = w1 + R2 @ qvel[pm.ball_dof:pm.ball_dof + 3]  # ball joint: relative, in child axes
        joint = pose.x[0] + R1 @ pm.params.r_s[0]
        v_joint = qvel[pm.free_dof:pm.free_dof + 3] + np.cross(w1, joint - pose.x[0])
        v2 = v_joint + np.cross(w2, pose.x[1] - joint)
        theta, theta_dot = _planar_joints(pm, qpos, qvel)
        R12 = foot_link_R(ModuleState(x_c=pose.x, R=pose.R), theta)
        legs = list(LEG_MODULE)
        k2 = pose.R[legs][..., :, 2]
        j2 = compose_z(pose.R[legs], theta[:, THETA2])[..., :, 1]
        w7 = (np.stack([w1, w2])[legs] + theta_dot[:, THETA2, None] * k2
              + (theta_dot[:, THETA19] + theta_dot[:, THETA21])[:, None] * j2)  # foot link: lower chain
        sph = module_euler(np.swapaxes(R12, -1, -2))
        theta[:, _SPHERICAL] = sph
        theta_dot[:, _SPHERICAL] = _spherical_rates(sph, R12, w7)
        return MeasuredState(x=pose.x, R=pose.R, v=np.stack([qvel[pm.free_dof:pm.free_dof + 3], v2]),
                          omega=np.stack([w1, w2]), theta=theta, theta_dot=theta_dot)

    # -------------------------------------------------------------------------------- stepping
    def _ctrl(self, cmd: PlantCommand, elapsed: float) -> F64:
        """ctrl = τ_ff + Kp q*(t) + Kd q̇* of the affine-bias drives."""
        g = self.pm.gains
        q_ref = cmd.q_ref + cmd.qd_ref * elapsed if g.target == 'linear' else cmd.q_ref
        tau = cmd.tau_ff if g.feedforward else 0.0
        return tau + self._kp * q_ref + self._kd * cmd.qd_ref

    def step(self, command: PlantCommand) -> PlantSample:
        """Report the state at t_k, then integrate to t_k+1 under ``command``.

        Args:
            command: the drives' command of tick k (see :class:`PlantCommand`).

        Returns:
            The :class:`PlantSample` of t_k.

        Raises:
            ShapeError: a command vector is not 24 finite values.
            SimulationError: MuJoCo diverged during the tick (the plant must not be stepped again).
        """
        cmd = PlantCommand(*(_vector24(v, n) for v, n in zip(command, PlantCommand._fields, strict=True)))
        m, d, pm = self.pm.model, self.data, self.pm
        qpos, qvel = d.qpos.copy(), d.qvel.copy()
        mujoco.mj_step1(m, d)  # kinematics, collisions at t_k
        d.ctrl[pm.actuator] = self._ctrl(cmd, 0.0)
        self._push(0)
        mujoco.mj_step2(m, d)  # drive and constraint forces at t_k, integration to t_k + dt
        sample = self._sample(qpos, qvel, cmd)
        dt = m.opt.timestep
        for j in range(1, self.substeps):
            d.ctrl[pm.actuator] = self._ctrl(cmd, j * dt)
            self._push(j)
            mujoco.mj_step(m, d)
        if any(d.warning[w].number for w in _DIVERGED):
            msg = (f'MuJoCo diverged between t = {self.t_ns * 1e-9:.3f} s and the next tick (bad accelerations): '
                   f'lower the drive gains or raise rate_hz (now {pm.settings.rate_hz!r} Hz)')
            raise SimulationError(msg)
        self.t_ns += self.dt_ns
        return sample

    def _push(self, j: int) -> None:
        """External forces of internal step j of this tick (:class:`~.settings.Push`, at the module CGs)."""
        if not self._pushes:
            return
        t = self.t_ns + j * self._step_ns
        force = np.zeros((2, 3))
        for body, start, stop, f in self._pushes:
            if start <= t < stop:
                force[body] += f
        self.data.xfrc_applied[self.pm.module_body, :3] = force

    # -------------------------------------------------------------------------------- readout
    def _contacts(self, normals: F64) -> tuple[F64, B8]:
        """Ground → foot forces (8, 3) in world axes and the in-contact mask (a force along the
        ground's normals (8, 3) under the feet), at the last step."""
        m, d = self.pm.model, self.data
        force = np.zeros((8, 3))
        local = np.zeros(6)
        for c in range(d.ncon):
            con = d.contact[c]
            g1, g2 = int(con.geom1), int(con.geom2)
            foot, sign = (self._foot_of_geom[g2], 1.0) if g2 in self._foot_of_geom else (
                self._foot_of_geom.get(g1), -1.0)  # MuJoCo: the force of geom1 on geom2
            if foot is None:
                continue
            mujoco.mj_contactForce(m, d, c, local)
            force[foot] += sign * (con.frame.reshape(3, 3).T @ local[:3])
        return force, np.einsum('ij,ij->i', force, normals) > 0.0

    def _sample(self, qpos: F64, qvel: F64, cmd: PlantCommand) -> PlantSample:
        pm, d, m = self.pm, self.data, self.pm.model
        theta, theta_dot = _planar_joints(pm, qpos, qvel)
        # θ15, θ16, θ17: Rx(θ15) Ry(θ16) Rz(θ17) = R_12ᵀ (eqs. 2.29–2.38), rates from Ω7
        R12 = d.xmat[pm.foot_body].reshape(8, 3, 3)
        vel6 = np.empty((8, 6))
        for i, body in enumerate(pm.foot_body):
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, int(body), vel6[i], 0)
        sph = module_euler(np.swapaxes(R12, -1, -2))
        sph = self._spherical_prev + wrap(sph - self._spherical_prev)
        self._spherical_prev = sph
        theta[:, _SPHERICAL] = sph
        theta_dot[:, _SPHERICAL] = _spherical_rates(sph, R12, vel6[:, :3])
        # modules: CG positions and frames c1, c2 (module 2's body frame has the axes of c2)
        R = d.xmat[pm.module_body].reshape(2, 3, 3).copy()
        x = np.stack([d.xpos[pm.module_body[0]], d.site_xpos[pm.module2_cg]])
        tw = np.empty((2, 6))
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, int(pm.module_body[0]), tw[0], 0)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, pm.module2_cg, tw[1], 0)
        feet = d.site_xpos[pm.foot_site].copy()
        n = pm.ground.normal_at(feet)  # (8, 3) the ground's normal under each foot
        force, contact = self._contacts(n)
        new = contact & ~self._was_in_contact
        self._touchdown[new] = feet[new]
        self._was_in_contact = contact
        disp = feet - self._touchdown
        slip = np.where(contact, np.linalg.norm(disp - np.einsum('ij,ij->i', disp, n)[:, None] * n, axis=-1), 0.0)
        effort = d.actuator_force[pm.actuator].copy()
        effort_ff = cmd.tau_ff.copy() if pm.gains.feedforward else np.zeros(24)
        return PlantSample(t_ns=self.t_ns, q=theta[:, ACTUATED_INDEX].ravel(),
                           qd=theta_dot[:, ACTUATED_INDEX].ravel(), effort=effort,
                           effort_ff=effort_ff, theta=theta, theta_dot=theta_dot, x=x, R=R, v=tw[:, 3:],
                           omega=tw[:, :3], feet=feet, contact_force=force, in_contact=contact, slip=slip)
