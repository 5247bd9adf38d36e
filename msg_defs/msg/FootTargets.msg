# Foot-tip targets of a legged robot at one instant (octopod: the gait scheduler's stance and
# swing targets), every leg in one message. Per-leg vectors are flat float64 arrays, leg-major:
# leg leg_name[i] has x, y, z at indices 3 i, 3 i + 1, 3 i + 2. Axes of header.frame_id
# (REP-103 "world", z up); SI units.
std_msgs/Header header

# Legs, e.g. "leg1".."leg8" (the gait's and the joint names' numbering).
string[] leg_name

# Foot-tip position [m], linear velocity [m/s] and linear acceleration [m/s^2]: 3 per leg.
float64[] position
float64[] velocity
float64[] acceleration
