"""Surface and curve expressions that pass the whitelist but used to hang the runner or crash it
with a traceback (docs/decisions/octopod-planning-bounded-expressions.md): each now ends the run
with exit code 2 and one line naming the parameter, the expression and the problem.

The runner refuses them while it checks the node parameters (the trajectory node builds the plan),
before any node starts. Core-level cases and the generated-expression property test are in
``test/octopod_ros/core/planning/test_expressions.py``.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from helpers.rosutil import run_runner

pytestmark = [pytest.mark.slow, pytest.mark.ros]

SIN10 = '0.01*' + 'sin(' * 10 + 'x' + ')' * 10
LINE = r'curve line from \(0\.0, 0\.0, 0\.0\) along \(1\.0, 0\.0, 0\.0\)'

# (case id: what the code did before the bounds, runner arguments, the one stderr line expected)
CASES: list[tuple[str, list[str], str]] = [
    ('nested exponentials of a large constant: hung for minutes',
     ['--surface', 'z - exp(exp(exp(100)))'],
     r"run_graph: error: parameter --surface = 'z - exp\(exp\(exp\(100\)\)\)': "
     r"--surface 'z - exp\(exp\(exp\(100\)\)\)': exp\(exp\(100\)\) grows beyond float range "
     r'\(\|value\| > 1e\+300\)'),
    ('exponential tower under powers: OverflowError traceback',
     ['--surface', 'z - 0.01*exp(((exp(exp(1000)))**64)**64)'],
     r"run_graph: error: parameter --surface = '.*': --surface '.*': exp\(1000\) grows beyond float range"),
    ('a constant squared in the gradient: OverflowError traceback',
     ['--surface', 'z - 0.01*sinh(atan2(700**64, atan2(1e-6, x)))'],
     r"run_graph: error: parameter --surface = '.*': --surface '.*': dF/dx: a number of about 1e\+364 grows "
     r'beyond float range'),
    ('log(0) on the curve: KeyError traceback',
     ['--surface', 'z - 0.01*(10**0.5 - log(1000*z))'],
     rf"run_graph: error: {LINE} on --surface 'z - 0\.01\*\(10\*\*0\.5 - log\(1000\*z\)\)': "
     r'dF/dz\(r\(gamma\)\): zoo \(a division by zero\) is not a finite real number'),
    ('DiracDelta in a derivative: NameError traceback',
     ['--surface', 'z - 0.01*sin(atan2(atan2(1e-6, x), atan2(1e-6, x)))'],
     rf"run_graph: error: {LINE} on --surface '.*': the 1st derivative of dF/dx\(r\(gamma\)\) in gamma: "
     r'DiracDelta\(.*\) involves DiracDelta, not one of the whitelisted smooth functions'),
    ('sin nested ten deep, the curve on it: derivative swell, 26 s for the four plans of a run',
     ['--surface', f'z - {SIN10}', '--curve', 'gamma', '0', SIN10.replace('x', 'gamma')],
     r"run_graph: error: --curve \(gamma, 0, .*\) on --surface '.*': too complex: "
     r'the \d(st|nd|rd) derivative of \S+ in gamma would have about \d+ nodes, '
     r'beyond the budget of 6000 for the whole expression \(docs/decisions/octopod-planning-bounded-expressions\.md\)'),
    ('nested exponentials in the curve: hung for minutes',
     ['--curve', 'gamma + 0.01*sinh(exp(exp(exp(pi**64))))', '0', '0'],
     r"run_graph: error: parameter --curve = \['gamma \+ 0\.01\*sinh\(exp\(exp\(exp\(pi\*\*64\)\)\)\)', '0', '0'\]: "
     r"--curve x\(gamma\) '.*': exp\(pi\*\*64\) grows beyond float range"),
]


@pytest.mark.parametrize(('args', 'expected'), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_expression_ends_the_run_with_one_line_exit_2(tmp_path: Path, domain_id: int, args: list[str],
                                                          expected: str) -> None:
    out = tmp_path / 'out'
    proc = run_runner(['octopod', '--duration', '1', '--output-dir', str(out), *args], domain_id, timeout=120.0)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr
    assert 'Traceback' not in proc.stdout + proc.stderr
    assert len(lines) == 1, proc.stderr
    assert re.match(expected, lines[0]), lines[0]
    assert args[0].removeprefix('--') in lines[0]  # names the parameter: surface or curve
    assert not out.exists()  # refused before anything is written
