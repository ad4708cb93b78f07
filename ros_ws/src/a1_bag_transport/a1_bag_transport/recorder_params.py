"""The recorder's topics and parameters, without ROS imports: a1-stack checks a parameter file against them before
any process starts, and the recorder node declares them."""

from __future__ import annotations

from a1_core.states import PHASE, STATE_NAMES
from a1_core.topics import LATCHED_TOPICS, SENSOR_TOPICS, TOPIC_TYPES, TOPICS, feedback_topic
from a1_ros.node_params import Param

FEEDBACK_NAMES = (*STATE_NAMES, PHASE)
# the stack's own topics are subscribed at once, without waiting for discovery, so no early sample is lost
STACK_TYPES = {
    **{TOPICS[key]: [type_name] for key, type_name in TOPIC_TYPES.items()},
    **{feedback_topic(n): ["a1_msgs/msg/FeedbackState"] for n in FEEDBACK_NAMES},
}
DEFAULT_TOPICS = list(STACK_TYPES)
SENSOR = {TOPICS[k] for k in SENSOR_TOPICS}
LATCHED = {TOPICS[k] for k in LATCHED_TOPICS}  # the per-state feedback topics stream (ros_io.PER_STATE_QOS)


PARAMETERS = {
    "output": Param("", "bag folder to create (it must not exist)"),
    "topics": Param(DEFAULT_TOPICS, "topics to record (relative names resolve in the recorder's namespace)"),
    "flush_period": Param(
        0.5, "seconds of wall or sim time between flushes to disk (what a SIGKILL may lose)", low=0.01, high=60.0
    ),
    "flush_messages": Param(5000, "messages between flushes to disk", low=1, high=10**7),
    "max_bag_duration": Param(
        0.0, "split the bag into files of this many seconds of log time (0: one file)", low=0.0, high=1e9
    ),
    "max_bag_size": Param(0, "split the bag into files of about this many bytes (0: one file)", low=0, high=2**62),
    "stop_drain": Param(
        0.0,
        "seconds a stop (SIGINT, SIGTERM) may go on recording while other nodes still publish a recorded topic, so"
        " nodes stopped at the same moment (ros2 launch) get their last messages into the bag (0: finish at once, as"
        " ros2 bag record; a second signal always finishes at once)",
        low=0.0,
        high=60.0,
    ),
}
