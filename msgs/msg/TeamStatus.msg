# State of the cooperative team, published by the coordinating node.

# waiting for all nodes and the first inputs
uint8 WAITING=0
# tracking the object trajectory
uint8 RUNNING=1
# holding the object at rest (trajectory finished or paused)
uint8 HOLDING=2
# stopped: a fault or a shutdown request; see reason
uint8 STOPPED=3

std_msgs/Header header

# one of the constants above
uint8 state

# human-readable reason for the current state (empty while RUNNING normally)
string reason

# per arm, all of the same length, in arm_id order
string[] arm_names
# inputs of the current step received
bool[] arm_ready
# arm reported a fault (limit, timeout, bad input)
bool[] arm_fault
