"""The octopod's runs for a sweep: the library path and the same figures from a graph's bag.

The library path (:func:`library_run`) runs what the run's graph runs, without ROS: the graph of
the spec (:func:`~octopod_ros.graph.octopod_graph`) gives every node its parameter values, each
node class builds its core from them (``check_parameters``: the same validation and the same core
objects as in a graph), and those cores are called over the whole walk at once:

* the plan (the gait node's: the body motion does not depend on the gait parameters, so it serves
  the trajectory node too) -> the IK, rates and accelerations of every tick
  (:func:`~octopod_ros.core.walk_joints`);
* dynamics and plant graphs: the Newton–Euler system of every tick with the run's force
  distribution, each tick solved cold as the dynamics node solves it
  (:func:`~octopod_ros.core.walk_force_distribution`, ``warm=False``);
* plant graph: the MuJoCo plant stepped tick by tick under the commands the plant node would
  receive (:func:`plant_loop`): τ_ff of the dynamics, the drives' targets from the plan's IK or,
  with ``feedback = 'swing_pose'``, from the controller's law at the measured module poses; with
  the balance controller (the plant graph's default; no dynamics node) the controller's whole
  command at the plant's state before each tick (:func:`balance_loop`), its τ_ff and F07 the
  run's torques and forces (no F12, no violation figures: NaN).

:func:`bag_figures` computes the same figures (:data:`octopod_ros.sweep.FIGURES`) from the bag of
the run's graph; a test checks that both paths agree on a short run (the same cores: equal to
solver tolerance).

The plan, its IK and rates and its required friction (:class:`PlannedWalk`) are functions of the
gait and IK nodes' values alone (:func:`~octopod_ros.sweep.plan_key`): the same for the runs of
one walk with either force distribution, any controller or plant. :func:`planned_walk` keeps the
last walk's (one entry), and a sweep gives the runs of one key to one worker one after the other
(:func:`closed_chain_sim.sweep.jobs.tasks_of`), so the required friction (~85 % of a dynamics
run) is computed once per walk (docs/decisions/sweep-speed.md); the figures are the same bits
as computed afresh (tested).
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np

from closed_chain_sim.core.errors import BranchJumpError, ClosedChainError, ShapeError
from closed_chain_sim.core.types import F64
from closed_chain_sim.runtime.clock.ticks import tick_count
from closed_chain_sim.runtime.graph.graph import RosValue
from closed_chain_sim.sweep.figures import Outcome, node_core, peak

from .core import ACTUATED_INDEX, ACTUATED_JOINT_NAMES, ModuleState, OctopodModel, OctopodParams, Plan, walk_joints
from .core.control import BalanceController, reference_at
from .core.control.loop import CONTACT_DEBOUNCE, debounced
from .core.control.reference import swing_phase
from .core.dynamics.contact_qp import VIOLATION_TOL
from .core.dynamics.walk_contact import WalkContact, plan_normals, walk_force_distribution, walk_required_mu
from .core.kinematics.ik import LegIK
from .core.kinematics.rates import LegRates
from .core.plant import OctopodPlant, PlantCommand, PlantRun, plant_metrics, swing_pose_targets
from .graph import octopod_graph
from .nodes.controller_node import ControllerCore, OctopodControllerNode
from .nodes.dynamics_node import DynamicsCore, OctopodDynamicsNode
from .nodes.gait_node import OctopodGaitNode
from .nodes.ik_node import OctopodIKNode
from .nodes.plant_node import OctopodPlantNode, PlantCore
from .runspec import CONTROLLERS, OctopodRun
from .sweep import PLANT_METRICS, plan_key
from .topics import LEG_NAMES

__all__ = ['PlannedWalk', 'bag_figures', 'balance_figures', 'balance_loop', 'friction_figures', 'library_run',
           'plan_prefix', 'planned_walk', 'plant_figures', 'plant_loop', 'walk_figures']



# ------------------------------------------------------------------------------ figures of arrays
def _joint_figures(prefix: str, values: F64) -> dict[str, float]:
    """``<prefix>_<joint>`` of a peak per actuator, (8, 3) in :data:`ACTUATED_JOINT_NAMES` order."""
    return dict(zip((f'{prefix}_{j}' for j in ACTUATED_JOINT_NAMES), values.reshape(24).tolist(), strict=True))


def walk_figures(theta_dot: F64, tau: F64 | None, F07: F64 | None, F12: F64 | None, violation: F64 | None
                 ) -> dict[str, float]:
    """The figures of a walk's arrays (time first; NaN rows are ticks without a value).

    Args:
        theta_dot: (N, 8, 9) joint rates of the IK, IK order [rad/s].
        tau: (N, 8, 3) commanded actuator torques [N m]; None without dynamics.
        F07: (N, 8, 3) foot forces [N]; F12: (N, 3) inter-module force [N] (any axes).
        violation: (N,) largest violation of the contact conditions per tick [N].
    """
    out = _joint_figures('rate_peak', peak(theta_dot[..., list(ACTUATED_INDEX)]))
    if tau is None or F07 is None or F12 is None or violation is None:
        return out
    out.update(_joint_figures('tau_peak', peak(tau)))
    out.update({f'F07_peak_{leg}': float(v) for leg, v in zip(LEG_NAMES, peak(np.linalg.norm(F07, axis=-1)),
                                                              strict=True)})
    out['F12_peak'] = float(peak(np.linalg.norm(F12, axis=-1)))
    finite = violation[np.isfinite(violation)]
    out['violation_ticks'] = float(np.count_nonzero(finite > VIOLATION_TOL))
    out['violation_max'] = float(finite.max()) if finite.size else float('nan')
    return out


def plant_figures(run: PlantRun, *, feedforward: bool) -> dict[str, float]:
    """The tracking figures (:data:`PLANT_METRICS`) and the applied torque peaks of a plant run."""
    metrics = plant_metrics(run, feedforward=feedforward)
    out = {column: metrics[key] for key, (column, _, _) in PLANT_METRICS.items()}
    out.update(_joint_figures('effort_peak', peak(run.effort).reshape(8, 3)))
    return out


# ------------------------------------------------------------------------------ the library path
def _node_values(run: OctopodRun) -> dict[str, dict[str, RosValue]]:
    """Each node's parameter values in the run's graph, by node name."""
    return {node.name: node.parameters for node in octopod_graph(run).nodes}


def plan_prefix(plan: Plan, n: int) -> Plan:
    """The first ``n`` ticks of ``plan`` (the part a run with ``stop_after`` simulates)."""
    if n >= plan.n:
        return plan
    cut = {f.name: getattr(plan, f.name)[:n] for f in dataclasses.fields(plan)
           if isinstance(getattr(plan, f.name), np.ndarray) and getattr(plan, f.name).shape[:1] == (plan.n,)}
    return dataclasses.replace(plan, **cut)


def library_run(run: OctopodRun) -> Outcome:
    """The figures of ``run`` computed with its graph's cores, without ROS (module docstring).

    Raises:
        RunRefused: a node's core refuses its parameters (the plan, the plant model).
        ClosedChainError: the IK or the dynamics fail on a tick of the walk (the run fails).
    """
    values = _node_values(run)
    walk = planned_walk(run, values)
    if run.graph.graph == 'kinematics':
        return Outcome(walk_figures(walk.rates.theta_dot, None, None, None, None))
    outcome = _library_dynamics(run, values, walk.plan, walk.ik, walk.rates)
    return dataclasses.replace(outcome, figures={**outcome.figures, **walk.friction})


@dataclasses.dataclass(frozen=True)
class PlannedWalk:
    """What every run of one walk computes alike (one :func:`~octopod_ros.sweep.plan_key`).

    Attributes:
        plan: the part of the plan the run simulates (the gait node's core).
        model: the robot model (the IK node's core).
        ik, rates: the plan's IK and joint rates of every tick (:func:`~octopod_ros.core.walk_joints`).
    """

    plan: Plan
    model: OctopodModel
    ik: LegIK
    rates: LegRates

    @functools.cached_property
    def friction(self) -> dict[str, float]:
        """The plan's required friction (:func:`friction_figures`), computed when first asked."""
        return friction_figures(self.model.params, self.plan)


_LAST_WALK: dict[str, PlannedWalk] = {}  # the last walk's work, by its plan key (one entry)


def planned_walk(run: OctopodRun, values: dict[str, dict[str, RosValue]] | None = None) -> PlannedWalk:
    """The plan, model, IK and rates of ``run`` (``values``: its graph's node values, None: built),
    the last walk's kept for the next run of the same walk (module docstring).

    Raises:
        RunRefused: the gait or IK node refuses its values.
        ClosedChainError: the IK fails on a tick of the walk.
    """
    values = values if values is not None else _node_values(run)
    key = plan_key(run, values)
    walk = _LAST_WALK.get(key)
    if walk is None:
        plan = node_core(OctopodGaitNode.check_parameters, values, OctopodGaitNode.NODE_NAME)
        plan = plan_prefix(plan, tick_count(run.simulated, plan.config.dt_ns))
        model: OctopodModel = node_core(OctopodIKNode.check_parameters, values, OctopodIKNode.NODE_NAME)
        walk = PlannedWalk(plan, model, *walk_joints(model, plan))
        _LAST_WALK.clear()
        _LAST_WALK[key] = walk
    return walk


def friction_figures(params: OctopodParams, plan: Plan) -> dict[str, float]:
    """The friction the plan needs: the largest μ* over its ticks and when
    (:func:`~octopod_ros.core.dynamics.walk_contact.walk_required_mu`, MuJoCo's pyramid; inf where
    no μ makes a tick contact-feasible). A function of the plan only: the library path and a bag
    of the run give the same value."""
    mu = walk_required_mu(params, plan).required.mu
    k = int(np.argmax(mu))
    return {'mu_required_max': float(mu[k]), 'mu_required_t': float(plan.t[k])}


def _library_dynamics(run: OctopodRun, values: dict[str, dict[str, RosValue]], plan: Plan, ik: LegIK,
                      rates: LegRates) -> Outcome:
    """The dynamics or plant figures of ``run`` (:func:`library_run` past the kinematics)."""
    kind = run.graph.graph
    if run.balanced:
        plant_core = node_core(OctopodPlantNode.check_parameters, values, OctopodPlantNode.NODE_NAME)
        ctl = node_core(OctopodControllerNode.check_parameters, values, OctopodControllerNode.NODE_NAME).balance
        assert ctl is not None
        recorded, failure = balance_loop(plant_core, ctl.controller, plan, ik, rates, sensed=ctl.sensed,
                                         phase=swing_phase(ctl.plan.stance) if ctl.sensed else None)
        figures = walk_figures(rates.theta_dot, None, None, None, None)
        if recorded.t.shape[0] >= 2:
            figures.update(balance_figures(recorded))
        return Outcome(figures, failure)
    dyn: DynamicsCore = node_core(OctopodDynamicsNode.check_parameters, values, OctopodDynamicsNode.NODE_NAME)
    plant: PlantCore | None = None
    controller: ControllerCore | None = None
    if kind == 'plant':
        plant = node_core(OctopodPlantNode.check_parameters, values, OctopodPlantNode.NODE_NAME)
        if OctopodControllerNode.NODE_NAME in values:
            controller = node_core(OctopodControllerNode.check_parameters, values, OctopodControllerNode.NODE_NAME)
    walk = walk_force_distribution(dyn.model.params, plan, distribution=dyn.distribution, static=dyn.static,
                                   model=dyn.contact, warm=False)
    figures = walk_figures(rates.theta_dot, walk.dynamics.tau, walk.dynamics.F07, walk.dynamics.F12,
                           _violation(walk))
    infeasible = _infeasible(walk)
    if plant is None:
        return Outcome(figures, infeasible)
    recorded, failure = plant_loop(plant, plan, ik.theta, rates.theta_dot, walk,
                                   controller if controller is not None and controller.feedback else None)
    if recorded.t.shape[0] >= 2:
        figures.update(plant_figures(recorded, feedforward=_feedforward(run)))
    return Outcome(figures, '; '.join(m for m in (infeasible, failure) if m))


def _infeasible(walk: WalkContact) -> str:
    """'' or the ticks the contact QP found no contact-feasible distribution for: the dynamics node
    reports each on /diagnostics (a failed tick of the graph) and publishes the least-violation
    fallback, as here."""
    if walk.distribution != 'contact_qp' or walk.feasible.all():
        return ''
    bad = np.flatnonzero(~walk.feasible)
    return (f'{bad.size} ticks without a contact-feasible force distribution (failed ticks of the graph), first: '
            f'{walk.messages[int(bad[0])]}')


def _feedforward(run: OctopodRun) -> bool:
    """Whether the run's drives add τ_ff (the drive mode's plant values)."""
    return bool(CONTROLLERS[run.controller.controller]['feedforward'])


def _violation(walk: WalkContact) -> F64:
    """(N,) the largest violation of the contact conditions per tick, as the dynamics node reports it."""
    return np.maximum(walk.normal_violation.max(axis=-1), walk.friction_violation.max(axis=-1))


def plant_loop(plant: PlantCore, plan: Plan, theta: F64, theta_dot: F64, walk: WalkContact,
               controller: ControllerCore | None = None) -> tuple[PlantRun, str]:
    """The plant node's loop over the plan's ticks: start at rest in the planned pose of tick 0 with
    the IK's angles; at tick k, command τ_ff = the dynamics' torques of k and the drives' targets
    q*, q̇* = the actuated joints of the plan's IK (or, with a swing-pose ``controller``, its targets
    at the plant's measured module poses of t_k), then step.

    Args:
        plant: the plant node's core (:class:`~octopod_ros.nodes.plant_node.PlantCore`).
        plan: the walk (its first ticks: the part simulated).
        theta, theta_dot: (N, 8, 9) the plan's IK angles and rates.
        walk: the force distribution of the plan's ticks.
        controller: the controller node's core with its feedback on, or None (the plan's targets).

    Returns:
        The recorded run (the ticks stepped) and '' or why the plant stopped (the tick named).
    """
    sim = OctopodPlant(plant.model, ModuleState(x_c=plan.x[0], R=plan.R[0]), theta[0], t0_ns=int(plan.t_ns[0]),
                       dt_ns=plant.dt_ns)
    tau = walk.dynamics.tau.reshape(-1, 24)
    rows: dict[str, list[F64]] = {k: [] for k in ('x', 'R', 'in_contact', 'force', 'slip', 'effort')}
    previous: F64 | None = None
    failure = ''
    for k in range(plan.n):
        targets = theta[k]
        if controller is not None:
            pose = sim.module_pose()
            try:
                swing = swing_pose_targets(controller.model, ModuleState(x_c=pose.x, R=pose.R), plan.feet_p[k],
                                           plan.stance[k], theta[k], previous=previous)
            except (BranchJumpError, ShapeError):
                pass  # the controller node sends the plan's targets for that tick
            else:
                targets = swing.theta
            previous = targets
        command = PlantCommand(tau[k], targets[:, list(ACTUATED_INDEX)].reshape(24),
                               theta_dot[k][:, list(ACTUATED_INDEX)].reshape(24))
        try:
            sample = sim.step(command)
        except (ClosedChainError, ValueError) as err:
            failure = f'octopod plant stopped at t = {plan.t[k]:.3f} s: {err}'
            break
        for key, value in (('x', sample.x), ('R', sample.R), ('in_contact', sample.in_contact),
                           ('force', sample.contact_force), ('slip', sample.slip), ('effort', sample.effort)):
            rows[key].append(np.asarray(value))
    n = len(rows['x'])
    return _plant_run(plan, rows, walk.dynamics.F07[:n], tau[:n]), failure


def _plant_run(plan: Plan, rows: dict[str, list[F64]], F07: F64, tau_cmd: F64) -> PlantRun:
    """The recorded run of a library loop: the plant's samples ``rows`` (one entry a tick) beside the
    plan's ticks, with the commanded foot forces (n, 8, 3) and torques (n, 24)."""
    n = len(rows['x'])
    return PlantRun(name='library', t=plan.t[:n], x_plan=plan.x[:n], R_plan=plan.R[:n],
                    x_meas=np.array(rows['x']).reshape(n, 2, 3), R_meas=np.array(rows['R']).reshape(n, 2, 3, 3),
                    stance=plan.stance[:n], in_contact=np.array(rows['in_contact'], dtype=bool).reshape(n, 8),
                    force=np.array(rows['force']).reshape(n, 8, 3), slip=np.array(rows['slip']).reshape(n, 8),
                    F07=F07, tau_cmd=tau_cmd, effort=np.array(rows['effort']).reshape(n, 24))


def balance_figures(run: PlantRun) -> dict[str, float]:
    """The plant's figures of a balance-controller run, with its commanded torque and planned foot
    force peaks (the controller's τ_ff and F07; F12 and the violations are not computed: NaN)."""
    out = plant_figures(run, feedforward=True)
    out.update(_joint_figures('tau_peak', peak(run.tau_cmd).reshape(8, 3)))
    out.update({f'F07_peak_{leg}': float(v) for leg, v in zip(LEG_NAMES, peak(np.linalg.norm(run.F07, axis=-1)),
                                                              strict=True)})
    out.update(F12_peak=float('nan'), violation_ticks=float('nan'), violation_max=float('nan'))
    return out


def balance_loop(plant: PlantCore, controller: BalanceController, plan: Plan, ik: LegIK, rates: LegRates, *,
                 sensed: bool = False, phase: F64 | None = None) -> tuple[PlantRun, str]:
    """The balance graph's loop without ROS: the plant node's start (at rest in the planned pose of
    tick 0 with the IK's angles), then per tick the controller's command at the plant's state before
    it (:meth:`~octopod_ros.core.plant.OctopodPlant.measure`) and one plant step; ``sensed``
    (``touchdown = 'sensed'``): with the plan's swing phase and the plant's contact reports of the
    two ticks before, as the controller node and :func:`~octopod_ros.core.control.loop.run_closed_loop`;
    ``phase``: (≥ N, 8) the swing phases of the whole walk (:func:`~octopod_ros.core.control.swing_phase`;
    None: of ``plan``'s ticks, which differ at the end of a shortened run).

    Returns:
        The recorded run and '' or why it stopped (the tick named).
    """
    sim = OctopodPlant(plant.model, ModuleState(x_c=plan.x[0], R=plan.R[0]), ik.theta[0], t0_ns=int(plan.t_ns[0]),
                       dt_ns=plant.dt_ns)
    normals = plan_normals(plan)
    rows: dict[str, list[F64]] = {k: [] for k in ('x', 'R', 'in_contact', 'force', 'slip', 'effort', 'tau', 'F07')}
    failure = ''
    for k in range(plan.n):
        contact = debounced(rows['in_contact']) if sensed and k >= CONTACT_DEBOUNCE else None
        try:
            out = controller.step(reference_at(plan, ik, rates, normals, k, phase),
                                  sim.measure()._replace(contact=contact))
            sample = sim.step(PlantCommand(out.tau_ff, out.q_ref, out.qd_ref))
        except (ClosedChainError, ValueError) as err:
            failure = f'tick {k} (t = {plan.t[k]:.3f} s): {err}'
            break
        for key, value in (('x', sample.x), ('R', sample.R), ('in_contact', sample.in_contact),
                           ('force', sample.contact_force), ('slip', sample.slip), ('effort', sample.effort),
                           ('tau', out.tau_ff), ('F07', out.F07)):
            rows[key].append(np.asarray(value))
    n = len(rows['x'])
    recorded = _plant_run(plan, rows, np.array(rows['F07']).reshape(n, 8, 3), np.array(rows['tau']).reshape(n, 24))
    return recorded, failure


# ------------------------------------------------------------------------------ a graph's bag
def bag_figures(run: OctopodRun, bag: Path) -> Outcome:
    """The figures of ``run`` from the bag of its graph (the recorded joint states, torque
    commands, dynamics results and, in a plant run, the plant's measurements).

    Raises:
        ValueError: the bag is not a run of this kind (a topic missing).
    """
    from .visuals.distribution import distribution_of  # the bag readers (and matplotlib): only here
    from .visuals.figures import load_walk
    from .visuals.plant_figures import load_plant_run

    walk = load_walk(bag)
    kind = run.graph.graph
    if kind == 'kinematics':
        return Outcome(walk_figures(walk.theta_dot, None, None, None, None))
    if run.balanced:
        figures = walk_figures(walk.theta_dot, None, None, None, None)
        figures.update(balance_figures(load_plant_run(bag)))
    else:
        violation = distribution_of(bag)[1]
        figures = walk_figures(walk.theta_dot, walk.tau, walk.F07, walk.F12, violation)
        if kind == 'plant':
            figures.update(plant_figures(load_plant_run(bag), feedforward=_feedforward(run)))
    figures.update(planned_walk(run).friction)
    return Outcome(figures)
