"""closed_chain_sim: shared core helpers and ROS 2 runtime for the diamond and octopod robots."""
