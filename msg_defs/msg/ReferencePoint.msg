# A full reference point of a trajectory: pose, velocity and acceleration at one instant.
# Frames follow REP-103 (header.frame_id, usually "world"); SI units.
std_msgs/Header header

# Desired pose of the tracked point (diamond: the tool point; octopod: a module CG).
geometry_msgs/Pose pose
# Linear [m/s] and angular [rad/s] velocity, expressed in header.frame_id.
geometry_msgs/Twist velocity
# Linear [m/s^2] and angular [rad/s^2] acceleration, expressed in header.frame_id.
geometry_msgs/Accel acceleration

# Path parameter of the time-scaling profile and its derivatives (e.g. the quintic s(t)),
# in the unit of the trajectory (1 for a normalised profile, m for arc length).
float64 s
float64 s_dot
float64 s_ddot

# Name of the trajectory (e.g. "T2_right_to_left"), so a bag is self-explaining.
string trajectory
