"""PyBullet simulation of the Unitree A1, the non-ROS rollout and the simulator node (no ROS imports at import)."""
