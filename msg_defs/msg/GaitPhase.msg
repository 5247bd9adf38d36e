# Gait state at one instant (octopod wave gait).
std_msgs/Header header
# Step counter since the start of the walk.
uint32 step_index
# Per-leg arrays of equal length, legs named "leg1".."leg8".
string[] leg_name
bool[] stance
# Swing progress in [0, 1] (0 for a stance leg).
float64[] swing_progress
