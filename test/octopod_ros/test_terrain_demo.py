"""The terrain walks (octopod_ros.terrain_demo): the sphere's circle of latitude through the plant with
the balance controller for its first 3 s — the plant on the exact sphere, the touchdown rules on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from octopod_ros.core.plant import GroundSphere
from octopod_ros.terrain_demo import goal_verdicts, run_terrain_walk, terrain_walk


@pytest.mark.plant
def test_the_sphere_walk_starts_on_the_sphere_and_tracks() -> None:
    tr = run_terrain_walk('sphere', ticks=301)
    assert isinstance(tr.ground, GroundSphere)
    assert tr.ground.radius == pytest.approx(4.0)
    res, fig = tr.result, tr.figures
    assert res.failure == ''
    assert res.run.t.shape == (301,)
    # the first swings have landed, each detected, on the sphere (tip within 1 mm of F = 0)
    assert fig['touchdowns'] >= 4 and fig['missed'] == 0
    assert fig['touchdown_error'] <= 1e-3
    # the measured robot stays on its plan on the curved ground
    assert fig['max_error'] < 2e-3
    assert fig['max_local_tilt'] < math.radians(1.0)
    assert fig['no_fall'] == 1.0 and fig['min_feet'] >= 5
    assert all(ok for _k, _v, _b, ok in goal_verdicts('sphere', fig))
    # the feet on the ground are on the sphere: |distance to the centre| = rho to the soft contact's depth
    down = res.run.in_contact
    r = np.linalg.norm(res.feet[down] - np.asarray(tr.ground.centre), axis=-1)
    assert np.abs(r - 4.0).max() < 1.5e-3


def test_an_unknown_walk_is_named() -> None:
    with pytest.raises(KeyError, match="unknown terrain walk 'moon'"):
        terrain_walk('moon')


def test_the_walks_run_specs_say_what_was_asked() -> None:
    from octopod_ros.runspec import OctopodRun
    from octopod_ros.terrain_demo import TERRAIN_WALKS, terrain_run

    names = {name: terrain_run(name).run_name() for name in TERRAIN_WALKS}
    assert names['bumps'] == 'line_plane_40s_roughness_amplitude0.01_touchdownsensed_dynamic_plant_balance'
    assert names['sphere'].startswith('curve-') and '_20s_foot_centermodule_' in names['sphere']
    for name in ('hill', 'waves'):
        assert '_40s_touchdownsensed_dynamic_plant_balance' in names[name]
    parsed = OctopodRun.parse_run_name(names['bumps'])
    assert parsed['touchdown'] == 'sensed' and parsed['roughness_amplitude'] == 0.01
    _cfg, rough = terrain_walk('bumps')
    spec = terrain_run('bumps')
    assert rough is not None and (spec.terrain.roughness_wavelength, spec.terrain.roughness_seed) == (
        rough.wavelength, rough.seed)
    assert terrain_run('sphere', stop_after=2.5).graph.stop_after == 2.5


def test_the_command_line_names_an_unknown_walk(capsys: pytest.CaptureFixture[str]) -> None:
    from octopod_ros.terrain_demo import main

    with pytest.raises(SystemExit) as exc:
        main(['moon'])
    assert exc.value.code == 2
    assert "unknown walks ['moon']" in capsys.readouterr().err
