"""ROS 2 glue shared by the node packages: topic I/O and QoS, parameter declaration, the executor, CDR codecs."""
