"""The pick-and-place figures of a cycle run, from its bag or from the library (what the demo prints).

From the bag of a cycle graph (:func:`bag_cycle_report`): the plant's measured tool point and rate
(``/diamond/measured_point``), the torque commands (``/diamond/torque_command``, saturated at
τ_max as the drive saturates them) and the torques the drive applied over each tick
(``/diamond/applied_torque``), on the ticks of ``/diamond/reference_point``; the plan of the run
(:meth:`~diamond_ros.runspec.DiamondRun.cycle_plan`) gives the place stamps and the place point B.
The figures are those of :func:`~diamond_ros.core.pick_place.cycle_figures` (García Gálvez 2008's
model for the joint rates; docs/diamond-pick-and-place.md):

# figure              meaning                                                       unit
# cycle_time          one cycle (dwell at A, go, dwell at B, back)                  s
# cycles_per_minute   60 / cycle_time                                               1/min
# tau_peak            max |τ| the drive applied (any actuator, any tick)            N m
# saturated_ticks     ticks the drive clipped at τ_max                              1
# rms_error, max_error  |measured − reference| of the tool point                    m
# placement_errors    |measured − B| at each place stamp                            m
# energy_per_cycle    Σ |τ_j θ̇_j| dt over the run / cycles                          J
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from .core import ACTUATED_JOINT_NAMES
from .core.pick_place import CycleRun, cycle_figures
from .runspec import DiamondRun
from .topics import APPLIED_TORQUE, MEASURED_POINT, REFERENCE_POINT, TORQUE_COMMAND

__all__ = ['CycleReport', 'bag_cycle_report', 'bag_series', 'describe', 'library_cycle_report']


class CycleReport(NamedTuple):
    """The figures of one cycle run (module docstring)."""

    cycle_time: float
    cycles_per_minute: float
    tau_peak: float
    tau_max: float
    saturated_ticks: int
    rms_error: float
    max_error: float
    placement_errors: tuple[float, ...]
    energy_per_cycle: float


def library_cycle_report(run: CycleRun) -> CycleReport:
    """The report of a library run (:func:`~diamond_ros.core.pick_place.run_cycles`)."""
    return CycleReport(run.cycle_time, run.cycles_per_minute, run.tau_peak, run.tau_max, run.saturated_ticks,
                       run.rms_error, run.max_error, run.placement_errors, run.energy_per_cycle)


def bag_cycle_report(run: DiamondRun, bag: Path | str) -> CycleReport:
    """The report of the cycle graph's bag ``bag`` of ``run`` (module docstring).

    Raises:
        ValueError: the bag is not a diamond cycle run (no reference points or applied torques).
        ParameterError: a place stamp missing among the bag's ticks.
    """
    from closed_chain_sim.runtime.bags.bag_arrays import aligned, by_name, grid, messages_by_stamp

    per_topic = messages_by_stamp(bag, [REFERENCE_POINT, MEASURED_POINT, TORQUE_COMMAND, APPLIED_TORQUE])
    t_ns, _ = grid(per_topic, REFERENCE_POINT, bag, 'a diamond run')
    _, applied_msgs = grid(per_topic, APPLIED_TORQUE, bag, 'a diamond cycle run')
    plan = run.cycle_plan()
    bound = plan.config.tau_max
    state = aligned(t_ns, {t: np.array((m.pose.position.x, m.pose.position.z, m.velocity.linear.x,
                                        m.velocity.linear.z)) for t, m in per_topic[MEASURED_POINT].items()}, (4,))

    def efforts(topic: str) -> dict[int, list[float]]:
        return {t: by_name(m.name, m.effort, ACTUATED_JOINT_NAMES, where=f'{bag} {topic} t = {t} ns')
                for t, m in per_topic[topic].items()}

    command = np.clip(aligned(t_ns, efforts(TORQUE_COMMAND), (2,)), -bound, bound)
    extreme = np.abs(np.array([by_name(m.name, m.effort, ACTUATED_JOINT_NAMES, where=str(bag))
                               for m in applied_msgs]))
    command[(t_ns >= plan.duration_ns) | ~np.isfinite(command[:, 0])] = 0.0  # no tick follows the last stamp
    figures = cycle_figures(run.robot_params(), plan, t_ns, state[:, :2], state[:, 2:], command)
    return CycleReport(figures.cycle_time, figures.cycles_per_minute, float(extreme.max()), bound,
                       int(np.sum(np.any(extreme >= bound, axis=1))), figures.rms_error, figures.max_error,
                       figures.placement_errors, figures.energy_per_cycle)


def bag_series(bag: Path | str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t [s] (n,), the applied torques' extremes per tick τ2, τ4 (n, 2) [N·m] (``/diamond/applied_torque``)
    and the measured θ̇2, θ̇4 (n, 2) [rad/s] (``/diamond/measured_joint_states``) of a cycle run's bag."""
    from closed_chain_sim.runtime.bags.bag_arrays import aligned, by_name, grid, messages_by_stamp

    from .core import JOINT_NAMES
    from .topics import MEASURED_JOINT_STATES

    per_topic = messages_by_stamp(bag, [APPLIED_TORQUE, MEASURED_JOINT_STATES])
    t_ns, applied = grid(per_topic, APPLIED_TORQUE, bag, 'a diamond cycle run')
    tau = np.array([by_name(m.name, m.effort, ACTUATED_JOINT_NAMES, where=str(bag)) for m in applied])
    rates = {t: by_name(m.name, m.velocity, JOINT_NAMES, where=str(bag))
             for t, m in per_topic[MEASURED_JOINT_STATES].items()}
    omega = aligned(t_ns, rates, (4,))[:, (0, 2)]
    return t_ns * 1e-9, tau, omega


def describe(r: CycleReport) -> str:
    """One line of a report (lengths in mm)."""
    place = ', '.join(f'{e * 1e3:.3f}' for e in r.placement_errors)
    return (f'cycle {r.cycle_time:.3f} s = {r.cycles_per_minute:.1f} cycles/min, peak |τ| {r.tau_peak:.3f} of '
            f'{r.tau_max:.3g} N·m ({r.saturated_ticks} saturated ticks), tracking RMS {r.rms_error * 1e3:.3f} / max '
            f'{r.max_error * 1e3:.3f} mm, placement [{place}] mm, {r.energy_per_cycle:.2f} J/cycle')
