# Foot contacts of a legged plant at one instant (the octopod's MuJoCo plant): one entry per foot,
# world frame (REP-103, z up), SI units. Vectors are flat, foot-major: foot i (of `name`) has
# x, y, z at indices 3i, 3i+1, 3i+2 (numpy: np.reshape(msg.force, (-1, 3))).
std_msgs/Header header

# Foot names, e.g. leg1 .. leg8.
string[] name

# True while the foot carries a normal force (touches the ground).
bool[] in_contact

# Ground -> foot contact force at the foot, world axes [N] (zero off the ground), 3 per foot.
float64[] force

# Foot-tip position, world frame [m], 3 per foot.
float64[] position

# Foot-tip displacement along the ground since the foot last touched down [m] (zero off the ground).
float64[] slip
