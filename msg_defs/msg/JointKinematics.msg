# Joint positions, velocities and accelerations of a mechanism (sensor_msgs/JointState carries no
# accelerations). Parallel arrays of equal length; rad, rad/s, rad/s^2 for revolute joints.
std_msgs/Header header
string[] name
float64[] position
float64[] velocity
float64[] acceleration
