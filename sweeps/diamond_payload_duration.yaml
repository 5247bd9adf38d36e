# Diamond: the motors' torques and the tracking of the T2 semi-ellipse (García Gálvez 2008, ch. 5)
# against the payload held at the tool and the traversal time, open loop (the thesis' replay of the
# ideal torques) and with joint PD.
#   python -m closed_chain_sim.sweep sweeps/diamond_payload_duration.yaml
#   python -m closed_chain_sim.sweep report output/sweeps/diamond_payload_duration.parquet
robot: diamond
table: output/sweeps/diamond_payload_duration.parquet
grid:
  payload_mass: [0.0, 0.25, 0.5, 1.0]
  duration: [1.5, 3.0, 6.0]
  controller: [none, pd]
