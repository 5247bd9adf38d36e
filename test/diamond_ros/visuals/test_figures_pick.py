"""Pick-and-place figures: both are written as valid PNGs from a plan (diamond_ros.visuals.figures_pick)."""

from __future__ import annotations

from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.pick_place import PickPlaceConfig, plan_cycles
from diamond_ros.visuals.figures_pick import cycle_torque_figure, workspace_figure

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def test_figures_are_pngs(tmp_path):
    plans = {timing: plan_cycles(APPENDIX_B, PickPlaceConfig(timing=timing, payload=0.1))
             for timing in ('time_optimal', 'quintic')}
    for path in (workspace_figure(APPENDIX_B, plans['time_optimal'], tmp_path / 'workspace.png'),
                 cycle_torque_figure(APPENDIX_B, plans, tmp_path / 'cycle_torques.png')):
        data = path.read_bytes()
        assert data.startswith(PNG_SIGNATURE) and len(data) > 20_000
