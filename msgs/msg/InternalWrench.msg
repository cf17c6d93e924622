# Internal wrench of one arm at one control step (paper eq. (24)).
# All wrenches are (force; torque) in N and N m, expressed in the object frame and reduced
# to the arm's grasp point unless a field says otherwise.

# stamp: sim (or wall) time of the step the measurement belongs to; frame_id: "object"
std_msgs/Header header

# Index of the arm in the team (1-based, the paper's i) and its name (node namespace), e.g. "arm1"
uint32 arm_id
string arm_name

# rho_i: the grasp point the wrenches below are reduced to, in the object frame, m; the ESTIMATED
# grasp the split used (the internal wrench node's grasp.rho), not the true one
geometry_msgs/Point grasp_point

# f_int,i: the arm's block of f_int = (I - G^+ G) f, eq. (24); stresses the object, moves nothing
geometry_msgs/Wrench internal

# f_ext,i: the arm's block of f_ext = G^+ G f, the part that contributes to the object's motion
geometry_msgs/Wrench external

# f_i: the measured end-effector wrench (wrist F/T sensor) transformed into the object frame
geometry_msgs/Wrench measured
