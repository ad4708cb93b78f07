# Sensor samples, oldest first: what joint_states, imu, foot_contacts and odom carry at the sensor
# rate, sample by sample. The simulator sends a control period's samples in one message in lockstep
# (the last at the control instant), so the estimator filters every 500 Hz sample without a DDS round
# trip per sample, and each sample in its own message in realtime (one message instead of four); a
# robot driver streams the four topics instead. Joints and legs in canonical order (FL, FR, RL, RR;
# hip roll, hip pitch, knee), SI units.
std_msgs/Header header
# Stamp (ns) of the first sample of the episode these samples belong to, as /a1/sim/episode_start
# announces it: a sample of a new episode that overtakes that notice (another topic) still starts the
# episode, instead of passing for the next sample of the episode it cut short; a start earlier than
# the estimator's current one is never applied (0: a source without episodes).
int64 episode_start_ns
# Stamp of each sample (ns since the clock's epoch); header.stamp is the last one's.
int64[] stamp_ns
# Per sample: 12 joint positions (rad), velocities (rad/s) and efforts (N m).
float64[] joint_position
float64[] joint_velocity
float64[] joint_effort
# Per sample: IMU orientation (x, y, z, w, base to world), angular velocity and specific force (base frame).
float64[] imu_orientation
float64[] imu_angular_velocity
float64[] imu_linear_acceleration
# Per sample: contact force on each of the 4 feet (x, y, z, world frame, N).
float64[] foot_force
# Per sample: odometry position and orientation (world frame) and linear velocity (base frame, as
# nav_msgs/Odometry's twist).
float64[] odom_position
float64[] odom_orientation
float64[] odom_linear_velocity
