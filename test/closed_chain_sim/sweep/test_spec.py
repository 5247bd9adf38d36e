"""Sweep specs: every combination validated before anything runs, each bad one named."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.sweep import SweepError
from closed_chain_sim.sweep.spec import load_sweep, sweep_from_data

REPO = Path(__file__).resolve().parents[3]


def test_runs_times_grid_in_order() -> None:
    """Each entry of ``runs`` meets every grid point (runs outermost, the first grid key slowest),
    on top of the base; the combinations' specs carry exactly those values."""
    sweep = sweep_from_data({
        'robot': 'octopod', 'base': {'duration': 10.0, 'gamma_f': 0.75},
        'runs': [{'surface': 'z', 'curve': ['line']}, {'surface': 'z - 0.1*x', 'curve': ['gamma', '0', '0.1*gamma']}],
        'grid': {'mode': ['static', 'dynamic'], 'plan.rate_hz': [50.0, 100.0]}})
    assert len(sweep.combinations) == 8
    assert sweep.swept == ('surface', 'curve', 'mode', 'rate_hz')
    got = [(c.spec.plan.surface, c.spec.dynamics.mode, c.spec.plan.rate_hz) for c in sweep.combinations]
    assert got == [(s, m, r) for s in ('z', 'z - 0.1*x') for m in ('static', 'dynamic') for r in (50.0, 100.0)]
    assert all(c.spec.plan.duration == 10.0 and c.spec.plan.gamma_f == 0.75 for c in sweep.combinations)
    assert [c.index for c in sweep.combinations] == list(range(8))
    assert len({c.run_name for c in sweep.combinations}) == 8


def test_no_runs_no_grid_is_the_base_run() -> None:
    sweep = sweep_from_data({'robot': 'diamond', 'base': {'controller': 'pd'}})
    assert [c.run_name for c in sweep.combinations] == ['T2_right_to_left_closed_loop']


@pytest.mark.parametrize(('data', 'match'), [
    ({'robot': 'octopod', 'grid': {'slope': [0.1]}}, r"grid: octopod runs have no option 'slope'"),
    ({'robot': 'octopod', 'base': {'speed': 1.0}}, r"base: octopod runs have no option 'speed'"),
    ({'robot': 'octopod', 'runs': [{'gait': 'wave'}]}, r"runs\[0\]: octopod runs have no option 'gait'"),
    ({'robot': 'octopod', 'base': {'duration': -1.0}}, r'base: --duration: parameter duration = -1.0 s: must be > 0'),
    ({'robot': 'walker'}, r"unknown robot 'walker'; registered: \['diamond', 'octopod'\]"),
    ({'robot': 'octopod', 'grids': {}}, r"unknown key\(s\) \['grids'\]"),
    ({'robot': 'octopod', 'grid': [1, 2]}, r'grid: expected a mapping'),
    (['robot', 'octopod'], r'expected a mapping with keys'),
])
def test_refusals_name_the_key(data: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        sweep_from_data(data)


def test_every_bad_combination_is_named_at_once() -> None:
    """Two bad values of one grid list give two problems, each naming its whole combination and
    the bound; nothing is half-validated."""
    with pytest.raises(SweepError) as err:
        sweep_from_data({'robot': 'octopod', 'grid': {'duration': [10.0, -5.0, 0.0], 'mu': [0.5, 1.0]}})
    problems = err.value.problems
    assert [c for c, _ in problems] == [{'duration': d, 'mu': m} for d in (-5.0, 0.0) for m in (0.5, 1.0)]
    assert all('parameter duration' in reason and 'must be > 0' in reason for _, reason in problems)
    assert "{duration: -5.0, mu: 0.5}" in str(err.value)


@pytest.mark.parametrize(('data', 'match'), [
    ({'robot': 'octopod', 'grid': {'duration': []}}, r'expected a non-empty list of values'),
    ({'robot': 'octopod', 'grid': {'duration': 10.0}}, r'expected a non-empty list of values'),
    ({'robot': 'octopod', 'runs': []}, r'expected a non-empty list of runs'),
])
def test_empty_grid_or_runs_refused(data: object, match: str) -> None:
    with pytest.raises(SweepError, match=match):
        sweep_from_data(data)


def test_combination_the_graph_cannot_run_is_named() -> None:
    """The run spec's checks across options apply to each combination (friction needs the plant)."""
    with pytest.raises(SweepError) as err:
        sweep_from_data({'robot': 'octopod', 'grid': {'graph': ['dynamics', 'plant'], 'friction': [2.0]}})
    assert err.value.problems == [({'graph': 'dynamics', 'friction': 2.0},
                                   '--friction needs the plant graph (--graph dynamics runs no node that uses them)')]


def test_runs_and_grid_may_not_set_one_option() -> None:
    with pytest.raises(SweepError, match=r"runs\[0\] sets \['duration'\], which the grid sweeps"):
        sweep_from_data({'robot': 'octopod', 'runs': [{'plan.duration': 5.0}], 'grid': {'duration': [10.0]}})


def test_two_combinations_of_one_run_refused() -> None:
    """Two entries that make the same run (one name) would share a row: refused."""
    with pytest.raises(SweepError, match=r"the same run as \{'duration': 3.0\}"):
        sweep_from_data({'robot': 'diamond', 'runs': [{'duration': 3.0}, {'controller': 'none'}]})


def test_expression_that_does_not_parse_is_refused_before_running() -> None:
    """The octopod's own check parses each free-text surface and curve once."""
    with pytest.raises(SweepError) as err:
        sweep_from_data({'robot': 'octopod', 'runs': [{'surface': 'z'}, {'surface': 'z - foo(x)'},
                                                      {'curve': ['gamma', '0', 'gamma**']}]})
    reasons = [r for _, r in err.value.problems]
    assert reasons[0].startswith("--surface: surface 'z - foo(x)': call of foo is not allowed")
    assert reasons[1].startswith('--curve: ')
    assert len(reasons) == 2


def test_cli_check_exit_codes(tmp_path: Path) -> None:
    """``--check``: exit 0 and the count for a valid spec; exit 2 and one message for a bad one."""
    good, bad = tmp_path / 'good.yaml', tmp_path / 'bad.yaml'
    good.write_text('robot: diamond\ngrid:\n  payload_mass: [0.0, 0.5]\n  controller: [none, pd]\n')
    bad.write_text('robot: diamond\ngrid:\n  payload_mass: [0.0, -0.5]\n')
    run = [sys.executable, '-m', 'closed_chain_sim.sweep']
    ok = subprocess.run([*run, str(good), '--check'], capture_output=True, text=True, check=False, cwd=REPO)
    assert ok.returncode == 0, ok.stderr
    assert '4 runs of diamond, all valid; swept: payload_mass, controller' in ok.stderr
    no = subprocess.run([*run, str(bad), '--check'], capture_output=True, text=True, check=False, cwd=REPO)
    assert no.returncode == 2
    assert no.stderr.startswith('sweep: error: 1 bad combination(s) of the sweep:\n  {payload_mass: -0.5}: ')
    assert 'Traceback' not in no.stderr
    missing = subprocess.run([*run, str(tmp_path / 'none.yaml')], capture_output=True, text=True, check=False)
    assert missing.returncode == 2 and 'No such file' in missing.stderr


def test_shipped_examples_are_valid() -> None:
    """Every sweep spec in sweeps/ validates."""
    specs = sorted((REPO / 'sweeps').glob('*.yaml'))
    assert len(specs) >= 3
    for path in specs:
        assert load_sweep(path).combinations
