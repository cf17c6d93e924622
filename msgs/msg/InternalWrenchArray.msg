# Internal wrenches of all arms of the team at one control step (paper eq. (24)).

# stamp: time of the step; frame_id: "object"
std_msgs/Header header

# One entry per arm, in arm_id order
InternalWrench[] arms
