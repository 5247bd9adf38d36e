"""The diamond's runs for a sweep: the library path and the same figures from a graph's bag.

The library path (:func:`library_run`) runs what the run's graph runs, without ROS: the graph of
the spec (:func:`~diamond_ros.graph.diamond_graph`) gives every node its parameter values, each
node class builds its core from them (``check_parameters``: the same validation and the same core
objects as in a graph), and those cores are called tick by tick as the nodes call them:

* the semi-ellipse sampled at every tick t_k = k · dt (the trajectory node) -> its IK and joint
  rates (the IK node, García Gálvez 2008 §3.3);
* dynamics graph: the command of tick k, τ_k = τ_ff(reference_k) (T4.149) plus the controller's
  feedback on the state measured at t_k (the dynamics node), and the plant's step from t_k to
  t_k+1 under it, held (zoh) or interpolated to the next command (the open loop's linear hold;
  :func:`~diamond_ros.core.step`, the plant node); the tracking error measured − reference at
  every tick. A step that leaves the workspace stops the plant, as the plant node stops.

:func:`bag_figures` computes the same figures (:data:`diamond_ros.sweep.FIGURES`) from the bag of
the run's graph; a test checks that both paths agree on a short run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.core.types import F64
from closed_chain_sim.runtime.clock.ticks import period_ns, tick_count
from closed_chain_sim.sweep.figures import Outcome, node_core, peak, rms

from .core import ACTUATED_JOINT_NAMES, JOINT_NAMES, check_configuration, dynamics_terms, ik_position, ik_velocity
from .core import step as plant_step
from .graph import diamond_graph
from .nodes.dynamics_node import DiamondDynamicsNode
from .nodes.ik_node import DiamondIKNode
from .nodes.plant_node import DiamondPlantNode
from .nodes.trajectory_node import DiamondTrajectoryNode
from .runspec import DiamondRun

__all__ = ['bag_figures', 'library_run', 'run_figures']

#: columns of the actuated joints in the (N, 4) joint arrays (θ2, θ3, θ4, θ5)
_ACTUATED = [JOINT_NAMES.index(j) for j in ACTUATED_JOINT_NAMES]


def run_figures(omega: F64, tau: F64 | None, err: F64 | None) -> dict[str, float]:
    """The figures of a run's arrays (time first; NaN rows are ticks without a value).

    Args:
        omega: (N, 4) joint rates of the IK [rad/s].
        tau: (N, 2) commanded torques τ2, τ4 [N m]; None without dynamics.
        err: (N, 2) tracking error measured − reference [m]; None without a plant.
    """
    out = {f'rate_peak_{j}': float(v) for j, v in zip(ACTUATED_JOINT_NAMES, peak(omega[:, _ACTUATED]), strict=True)}
    if tau is not None:
        out.update({f'tau_peak_{j}': float(v) for j, v in zip(ACTUATED_JOINT_NAMES, peak(tau), strict=True)})
    if err is not None:
        e = np.linalg.norm(err, axis=-1)
        e = e[np.isfinite(e)]
        if e.size:
            out.update(error_rms=rms(e), error_max=float(e.max()), error_final=float(e[-1]))
    return out


def library_run(run: DiamondRun) -> Outcome:
    """The figures of ``run`` computed with its graph's cores, without ROS (module docstring).

    Raises:
        RunRefused: a node's core refuses its parameters (a trajectory outside the workspace).
        ClosedChainError: the IK fails on a reference (the run fails).
    """
    values = {node.name: node.parameters for node in diamond_graph(run).nodes}
    traj = node_core(DiamondTrajectoryNode.check_parameters, values, DiamondTrajectoryNode.NODE_NAME)
    p = node_core(DiamondIKNode.check_parameters, values, DiamondIKNode.NODE_NAME)
    dt_ns = period_ns(run.graph.rate_hz)
    t = (np.arange(tick_count(run.plan.duration, dt_ns), dtype=np.int64) * dt_ns).astype(np.float64) * 1e-9
    ref = traj.sample(t)
    ik = ik_position(p, ref.q)
    check_configuration(p, ik, where='reference')
    omega = ik_velocity(p, ik, ref.qd)
    if run.graph.graph == 'kinematics':
        return Outcome(run_figures(omega, None, None))
    dyn = node_core(DiamondDynamicsNode.check_parameters, values, DiamondDynamicsNode.NODE_NAME)
    plant = node_core(DiamondPlantNode.check_parameters, values, DiamondPlantNode.NODE_NAME)
    feedforward = np.array([dynamics_terms(dyn.p, ref.q[k], ref.qd[k], ref.qdd[k]).tau for k in range(t.size)])
    state = np.concatenate((ref.q[0] + plant.offset, np.zeros(2)))
    taus: list[F64] = []
    errors: list[F64] = []
    failure = ''
    for k in range(t.size):
        tau = feedforward[k]
        if dyn.controller is not None:
            tau = tau + dyn.controller(float(t[k]), state[:2], state[2:], traj.sample(float(t[k])))
        taus.append(tau)
        errors.append(state[:2] - ref.q[k])
        if k + 1 == t.size:
            break
        try:
            state = plant_step(plant.p, state, tau, plant.dt_ns * 1e-9, rtol=plant.rtol, atol=plant.atol,
                               tau_end=feedforward[k + 1] if plant.linear_hold else None)
        except ClosedChainError as err:
            failure = f'plant stopped at t = {t[k]:.3f} s: {err}'
            break
    tau_all = np.array(taus) if dyn.controller is not None else feedforward  # open loop: every tick commanded
    return Outcome(run_figures(omega, tau_all, np.array(errors)), failure)


def bag_figures(run: DiamondRun, bag: Path) -> Outcome:
    """The figures of ``run`` from the bag of its graph (the IK's joint states, the torque
    commands and the plant's tracking error).

    Raises:
        ValueError: the bag is not a diamond run (no reference points).
    """
    from .visuals.figures import load_run  # the bag reader (and matplotlib): only here

    data = load_run(bag)
    if run.graph.graph == 'kinematics':
        return Outcome(run_figures(data.omega, None, None))
    return Outcome(run_figures(data.omega, data.tau, data.err))
