# Octopod plant: the drives' joint-PD gains against the ground's friction, tracking the thesis walk
# (10 s of it at the thesis speed) with the minimum-norm feedforward + joint PD; read cg_error_rms.
#   python -m closed_chain_sim.sweep sweeps/octopod_plant_gains_friction.yaml
#   python -m closed_chain_sim.sweep report output/sweeps/octopod_plant_gains_friction.parquet --metric cg_error_rms
robot: octopod
table: output/sweeps/octopod_plant_gains_friction.parquet
base:
  graph: plant
  duration: 10.0
  gamma_f: 0.75
runs:                               # Kp, Kd of theta2, theta6, theta19 [N m/rad, N m s/rad], Kd/Kp = 25 ms
  - {kp: [100.0, 100.0, 100.0], kd: [2.5, 2.5, 2.5]}
  - {kp: [200.0, 200.0, 200.0], kd: [5.0, 5.0, 5.0]}
  - {kp: [400.0, 400.0, 400.0], kd: [10.0, 10.0, 10.0]}
grid:
  friction: [0.6, 1.0, 1.5, 2.0]
