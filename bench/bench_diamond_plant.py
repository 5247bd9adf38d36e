"""The diamond plant step and the closed-loop node work per tick, fast paths beside the readable code
(docs/decisions/speed-diamond-plant-step.md, docs/decisions/diamond-readable-forms.md).

    . scripts/env.sh && python bench/bench_diamond_plant.py [--repeat 5]

Rows, per call (best of ``--repeat``), each beside the readable form (tested equal:
test/diamond_ros/core/test_plant_step.py, test/diamond_ros/core/test_fast.py,
test/diamond_ros/nodes/test_node_messages.py):

* one plant tick (T2 closed loop, 10 ms, DOP853 rtol 1e-10, zero-order hold), over the 300 ticks
  of the run: ``step_fast`` (DOP853 stepped directly, float right-hand side and margin) against
  ``step`` (solve_ivp, numpy ``forward_dynamics`` right-hand side, margin event by
  ``reach_slack`` / ``singularity_margins``);
* the right-hand side alone: ``forward_dynamics_floats`` against ``forward_dynamics``;
* the per-tick core calls of the closed loop's nodes on one sample (IK + rates + accelerations,
  the feedforward dynamics terms, the joint PD, the plant's measured state);
* reading a received ``ReferencePoint``: ``plane_point`` on the CDR bytes against rclpy's
  ``deserialize_message`` + ``plane_vectors``; building one: ``point_msg``.

The load average is printed beside the figures (2 shared cores: figures under load are noisy).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from rclpy.serialization import deserialize_message, serialize_message

from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros.core import (
    APPENDIX_B,
    JointPD,
    dynamics_terms,
    forward_dynamics,
    ik_acceleration,
    ik_position,
    ik_velocity,
    semi_ellipse,
    step,
    step_fast,
)
from diamond_ros.core.fast import forward_dynamics_floats
from diamond_ros.core.trajectory import ReferencePoint as ReferenceSample
from diamond_ros.nodes.common import plane_point, plane_vectors, point_msg
from diamond_ros.runspec import DEFAULT_GAINS

P = APPENDIX_B


def per_call(fn: Callable[[], object], number: int, repeat: int) -> float:
    """Best time of one call over ``repeat`` rounds of ``number`` calls [s]."""
    best = float('inf')
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def closed_loop_ticks() -> list[tuple[np.ndarray, np.ndarray]]:
    """(state, torque) of every tick of the T2 closed loop (joint PD, 3 mm start offset)."""
    traj, pd = semi_ellipse('T2', 'right_to_left'), JointPD(*DEFAULT_GAINS['pd'], P)
    state = np.concatenate((traj.sample(0.0).q + np.array([0.003, -0.002]), np.zeros(2)))
    out = []
    for k in range(300):
        ref = traj.sample(k * 0.01)
        tau = dynamics_terms(P, ref.q, ref.qd, ref.qdd).tau + pd(k * 0.01, state[:2], state[2:], ref)
        out.append((state, tau))
        state = step_fast(P, state, tau, 0.01)
    return out


def load() -> str:
    return f'load {os.getloadavg()[0]:.2f}'


def row(what: str, fast: float, readable: float) -> None:
    print(f'  {what:44s} {fast * 1e6:8.1f} us   readable {readable * 1e6:8.1f} us   ({readable / fast:4.1f}x; '
          f'{load()})')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeat', type=int, default=5)
    args = parser.parse_args()
    ticks = closed_loop_ticks()

    def all_steps(fn: Callable[[np.ndarray, np.ndarray], object]) -> Callable[[], None]:
        return lambda: [fn(s, tau) for s, tau in ticks] and None

    print(f'bench_diamond_plant: {os.cpu_count()} cores, {load()} at start')
    fast = per_call(all_steps(lambda s, tau: step_fast(P, s, tau, 0.01)), 1, args.repeat) / len(ticks)
    slow = per_call(all_steps(lambda s, tau: step(P, s, tau, 0.01)), 1, args.repeat) / len(ticks)
    row('plant step, one 10 ms tick (T2 closed loop)', fast, slow)
    s, tau = ticks[150]
    x, y, xd, yd = s.tolist()
    t2, t4 = tau.tolist()
    q1, qd1, tau1 = s[None, :2], s[None, 2:], tau[None]  # a batch of one takes the readable numpy path
    row('right-hand side (forward dynamics, one stage)',
        per_call(lambda: forward_dynamics_floats(P, x, y, xd, yd, t2, t4), 2000, args.repeat),
        per_call(lambda: forward_dynamics(P, q1, qd1, tau1), 2000, args.repeat))
    traj, pd = semi_ellipse('T2', 'right_to_left'), JointPD(5.0, 0.2, P)
    ref = traj.sample(1.5)

    r1 = ref._replace(q=ref.q[None], qd=ref.qd[None], qdd=ref.qdd[None])

    def ik_tick(r: ReferenceSample) -> None:
        ik = ik_position(P, r.q)
        ik_acceleration(P, ik, ik_velocity(P, ik, r.qd), r.qdd)

    def plant_measured(q: np.ndarray, qd: np.ndarray, torque: np.ndarray) -> None:
        ik = ik_position(P, q)
        ik_velocity(P, ik, qd)
        forward_dynamics(P, q, qd, torque)

    # one sample (2,): the float path of diamond_ros.core.fast; a batch of one (1, 2): the readable numpy path
    for what, fn, readable in (
            ('IK + rates + accelerations (one sample)', lambda: ik_tick(ref), lambda: ik_tick(r1)),
            ('dynamics terms (one sample)', lambda: dynamics_terms(P, ref.q, ref.qd, ref.qdd),
             lambda: dynamics_terms(P, r1.q, r1.qd, r1.qdd)),
            ('joint PD (one sample)', lambda: pd(1.5, s[:2], s[2:], ref), lambda: pd(1.5, q1, qd1, r1)),
            ("plant's measured state (IK, rates, q̈)", lambda: plant_measured(s[:2], s[2:], tau),
             lambda: plant_measured(q1, qd1, tau1))):
        row(what, per_call(fn, 2000, args.repeat), per_call(readable, 2000, args.repeat))
    msg = point_msg(1_500_000_000, s[:2], s[2:], np.array([0.5, -0.2]), 'T2_right_to_left', (0.5, 0.3, 0.1))
    data = serialize_message(msg)
    row('read a received ReferencePoint',
        per_call(lambda: plane_point(data), 2000, args.repeat),
        per_call(lambda: plane_vectors(deserialize_message(data, ReferencePoint)), 2000, args.repeat))
    build = per_call(lambda: point_msg(1_500_000_000, s[:2], s[2:], s[2:], 'T2', (0.5, 0.3, 0.1)), 2000, args.repeat)
    print(f'  {"build a ReferencePoint (point_msg)":44s} {build * 1e6:8.1f} us   ({load()})')
    print(f'{load()} at the end')


if __name__ == '__main__':
    main()
