"""The robot's conventions and the no-ROS, no-PyBullet cores that training, the nodes and the offline tools share."""
