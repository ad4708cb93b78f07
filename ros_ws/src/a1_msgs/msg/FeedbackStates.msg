# Every feedback state of one estimator sample in one message: what a policy node subscribes to.
# One reliable write per control step instead of one per state (a write costs 0.04-0.1 ms here, and the
# policy waited for its last input), with the same values as the a1/feedback/<name> topics carry.
std_msgs/Header header
# Control step counter k of the sample (the phase clock).
uint32 step
# State names from the canonical list (joint_position ... joint_velocity, and phase), with their sizes.
string[] names
uint32[] sizes
# The states' values, concatenated in the order of names.
float64[] values
