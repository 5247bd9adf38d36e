# Result of an inverse-dynamics computation at one instant.
std_msgs/Header header

# Actuated joints and their torques [N m] (or forces [N] for prismatic joints).
string[] joint_name
float64[] effort

# Named reaction wrenches (joint reactions, foot forces, inter-module force), each applied at
# its own joint point, world axes. Force [N] and moment [N m] are flat float64 arrays, 3 per
# reaction, reaction-major: reaction_name[i] has x, y, z at indices 3 i, 3 i + 1, 3 i + 2.
string[] reaction_name
float64[] reaction_force
float64[] reaction_moment

# Model terms in generalised coordinates when the model has them (diamond: q = (x, z) in the
# world x-z plane): row-major mass matrix [kg], velocity term K(q, qd) qd [N], gravity G [N].
float64[] mass_matrix
float64[] velocity_term
float64[] gravity

# Residual norm of the solved system (0 for an exactly determined model).
float64 residual

# How the reactions were chosen where the system is redundant: octopod 'min_norm' (the thesis'
# minimum-norm solution) or 'contact_qp' (minimum norm with unilateral contact and friction);
# empty for a determined model (diamond).
string force_distribution

# Largest violation of the contact conditions over the stance feet [N] (normal force below f_min,
# friction force outside the pyramid); 0 where every condition holds. Details on /diagnostics.
float64 contact_violation
