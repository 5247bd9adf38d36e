"""The controller's table of the plan's required μ (PlanFriction): one per walk and robot in a
process, its ticks the bits of a fresh computation in the same blocks, another walk its own table;
the blocks computed ahead by the helper process the same bits as here."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from closed_chain_sim.spec.param import validate_values
from octopod_ros.core.dynamics.newton_euler import assemble_blocks
from octopod_ros.core.dynamics.required_mu import required_mu
from octopod_ros.core.kinematics.body import BodyKinematics
from octopod_ros.nodes.common import robot_params, walk_plan
from octopod_ros.nodes.controller_node import OctopodControllerNode, plan_friction
from octopod_ros.nodes.plan_friction import TASK, PlanFriction, helper


def _values(**overrides: object) -> object:
    return validate_values(OctopodControllerNode.all_params(), {'duration': 10.0, 'gamma_f': 0.75, **overrides})


def test_one_table_per_walk_shared_and_equal_to_a_fresh_one() -> None:
    first = plan_friction(_values())  # type: ignore[arg-type]
    mu = [first.at(k) for k in range(15)]  # ticks 0..14: blocks [0, 10) and [10, 20)
    again = plan_friction(_values(law='balance'))  # type: ignore[arg-type]  # a parameter outside the walk
    assert again is first
    assert np.all(np.isfinite(again.mu[:20])) and np.all(np.isnan(again.mu[20:]))  # nothing recomputed
    assert [again.at(k) for k in range(15)] == mu
    fresh = PlanFriction(first.params, walk_plan(_values()))  # type: ignore[arg-type]
    assert [fresh.at(k) for k in range(15)] == mu  # the same bits as a table of its own
    kin = BodyKinematics(*(np.asarray(f)[:10] for f in first.kin))
    direct = required_mu(assemble_blocks(first.params, kin, first.stance[:10]), first.normals[:10]).mu
    np.testing.assert_array_equal(direct, mu[:10])
    other = plan_friction(_values(gamma_f=0.6))  # type: ignore[arg-type]
    assert other is not first and other.mu.shape == first.mu.shape
    assert other.at(500) != first.at(500)



def test_the_helper_process_gives_the_bits_of_the_blocks_computed_here() -> None:
    values = _values(gamma_f=0.6)
    params, plan = robot_params(values), walk_plan(values)  # type: ignore[arg-type]
    here = PlanFriction(params, plan)
    ahead = PlanFriction(params, plan, ahead=True)
    helper()[1].result(timeout=120)  # the helper runs: the next tasks go to it
    ticks = range(0, 3 * TASK + 7)
    got = [ahead.at(k) for k in ticks]
    assert ahead.pending  # tasks beyond the last tick asked were handed out
    assert all(t * TASK >= len(ticks) - TASK for t in ahead.pending)
    assert got == [here.at(k) for k in ticks]
    taken = np.flatnonzero(np.isfinite(ahead.mu))
    assert taken.size > len(ticks)  # ... and some came back beyond the ticks asked
    np.testing.assert_array_equal(ahead.mu[taken], [here.at(int(k)) for k in taken])
    ahead.cancel()


def test_blocks_are_aligned_whatever_tick_is_asked_first() -> None:
    values = _values()
    first = PlanFriction(robot_params(values), walk_plan(values))  # type: ignore[arg-type]
    mu15 = first.at(15)
    assert np.isfinite(first.mu[10:20]).all() and np.isnan(first.mu[:10]).all() and np.isnan(first.mu[20:]).all()
    kin = BodyKinematics(*(np.asarray(f)[10:20] for f in first.kin))
    direct = required_mu(assemble_blocks(first.params, kin, first.stance[10:20]), first.normals[10:20]).mu
    assert mu15 == direct[5]


def test_the_helper_imports_no_rclpy() -> None:
    """The helper process imports :mod:`octopod_ros.nodes.plan_friction` to run its tasks: no rclpy there."""
    code = ('import sys, octopod_ros.nodes.plan_friction, closed_chain_sim.runtime.nodes.node_main\n'
            'print(sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags")))\n')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == '[]'


POOL_WORKER_SCRIPT = '''
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

def run_of_a_pool_worker():
    from closed_chain_sim.spec.param import validate_values
    from octopod_ros.nodes.common import robot_params, walk_plan
    from octopod_ros.nodes.controller_node import OctopodControllerNode
    from octopod_ros.nodes.plan_friction import TASK, PlanFriction, helper
    values = validate_values(OctopodControllerNode.all_params(), {'duration': 10.0, 'gamma_f': 0.75})
    table = PlanFriction(robot_params(values), walk_plan(values), ahead=True)
    helper()[1].result(timeout=120)
    mu = [table.at(k) for k in range(2 * TASK)]
    table.cancel()  # the end of the run (the controller node's destroy_node)
    return len(mu)

if __name__ == '__main__':
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context('spawn')) as pool:
        print(pool.submit(run_of_a_pool_worker).result())
'''


def test_a_pool_worker_that_ran_the_helper_exits(tmp_path: Path) -> None:
    # a pool worker joins its children when it exits: a helper left waiting for tasks held the
    # demo's pool for ever after its last run (found by `make demo`)
    script = tmp_path / 'pool_worker.py'
    script.write_text(POOL_WORKER_SCRIPT, encoding='utf-8')
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=180, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [str(2 * TASK)]
