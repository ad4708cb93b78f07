# Live saliency: how much each feedback state moved the policy's action at one control step.
std_msgs/Header header
# Control step k of the policy step it describes.
uint32 step
# The policy's input states (its layout's order; the phase vector last, when it has one).
string[] names
# Mean over the state's input dimensions of the absolute integrated gradients of tanh(mean), summed over the
# 12 actions (zero baseline): the per-step G of the offline tool (a1-saliency analyze), grouped by state.
float64[] importance
# The same, normalised to sum to 1 over the feedback states (the phase vector excluded; 0 for it).
float64[] share
