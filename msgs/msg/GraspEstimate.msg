# Estimated grasp of one arm on the object (paper section IV: rho_i^o, eta_i^o).

# stamp: time of the estimate; frame_id: "object"
std_msgs/Header header

# Index of the arm in the team (1-based) and its name (node namespace)
uint32 arm_id
string arm_name

# rho_i^o: grasp point in the object frame, m
geometry_msgs/Point rho

# eta_i^o: grasp orientation relative to the object frame (ROS order x, y, z, w)
geometry_msgs/Quaternion eta

# true once the estimate has settled (change below the estimator's tolerance)
bool converged

# size of the last update of rho (m), a measure of how settled the estimate is
float64 residual
