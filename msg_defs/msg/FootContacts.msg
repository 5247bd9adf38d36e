# Foot contacts of a legged plant at one instant (the octopod's MuJoCo plant): one entry per foot,
# parallel arrays of equal length, world frame (REP-103, z up), SI units.
std_msgs/Header header

# Foot names, e.g. leg1 .. leg8.
string[] name

# True while the foot carries a normal force (touches the ground).
bool[] in_contact

# Ground -> foot contact force at the foot, world axes [N] (zero off the ground).
geometry_msgs/Vector3[] force

# Foot-tip position, world frame [m].
geometry_msgs/Point[] position

# Foot-tip displacement along the ground since the foot last touched down [m] (zero off the ground).
float64[] slip
