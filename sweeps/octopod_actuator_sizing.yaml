# Octopod actuator sizing (Silva Rico 2009, conclusions: the torque each actuator must give and the
# force each body bears on the surfaces it walks): the thesis' 3 m walk (along x) up slopes 0 to 0.3,
# at three speeds (the walk in 30, 40 = the thesis, and 60 s), with both force distributions
# (the thesis' minimum norm, and the contact QP with friction mu = 2).
#   python -m closed_chain_sim.sweep sweeps/octopod_actuator_sizing.yaml
#   python -m closed_chain_sim.sweep report output/sweeps/octopod_actuator_sizing.parquet
robot: octopod
table: output/sweeps/octopod_actuator_sizing.parquet
base:
  graph: dynamics
  gamma_f: 3.0
  mu: 2.0
runs:                               # the surface z = s x and the line on it go together
  - {surface: z, curve: [line]}
  - {surface: z - 0.1*x, curve: [gamma, '0', 0.1*gamma]}
  - {surface: z - 0.2*x, curve: [gamma, '0', 0.2*gamma]}
  - {surface: z - 0.3*x, curve: [gamma, '0', 0.3*gamma]}
grid:
  duration: [30.0, 40.0, 60.0]
  force_distribution: [min_norm, contact_qp]
