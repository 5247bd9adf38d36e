# Diamond pick-and-place (docs/diamond-pick-and-place.md): the standard test cycle on the working
# rectangle, time-optimal, against the payload picked at A and placed at B and the actuators'
# torque bound tau_max (the timing's and the plant's saturation), payload known to the controller.
# Figures per run: cycles per minute, placement error, saturated ticks, peak torques, energy.
#   python -m closed_chain_sim.sweep sweeps/diamond_cycle_payload_tau_max.yaml
#   python -m closed_chain_sim.sweep report output/sweeps/diamond_cycle_payload_tau_max.parquet
robot: diamond
table: output/sweeps/diamond_cycle_payload_tau_max.parquet
base:
  graph: cycle
  cycles: 2
grid:
  pick_payload: [0.0, 0.1, 0.3]
  tau_max: [1.5, 2.0, 3.0]
