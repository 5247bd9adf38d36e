# Reference motion of several rigid bodies at one instant (octopod: the CGs of its two modules),
# every body in one message. Per-body values are flat float64 arrays, body-major: body_name[i] has
# x, y, z at indices 3 i, 3 i + 1, 3 i + 2 of the vectors and x, y, z, w at 4 i .. 4 i + 3 of the
# orientation. Axes of header.frame_id (REP-103 "world", z up); SI units.
std_msgs/Header header

# Bodies, e.g. "module1", "module2".
string[] body_name

# Position of the tracked point [m], 3 per body.
float64[] position
# Orientation of the body frame in header.frame_id as a unit quaternion x, y, z, w, 4 per body.
float64[] orientation
# Linear [m/s] and angular [rad/s] velocity, 3 per body.
float64[] linear_velocity
float64[] angular_velocity
# Linear [m/s^2] and angular [rad/s^2] acceleration, 3 per body.
float64[] linear_acceleration
float64[] angular_acceleration

# Path parameter of the time-scaling profile and its derivatives, in the unit of the trajectory
# (octopod: module-1 arc length [m], [m/s], [m/s^2]).
float64 s
float64 s_dot
float64 s_ddot

# Name of the trajectory (e.g. "line_z"), so a bag is self-explaining.
string trajectory
