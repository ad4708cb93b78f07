# The A1 stack in real time: free-running at wall-clock rate, like a robot (a1-stack run / ros2 launch).
a1_sim:
  ros__parameters:
    mode: realtime
    publish_rate_hz: 500.0
    truth_rate_hz: 25.0   # /a1/odom and ground truth once per control period (what the estimator and metrics use)
    duration: 10.0
    sim:
      scenario: flat
      seed: 0
    initial_pose:
      height: 0.3
a1_estimator:
  ros__parameters:
    use_sim_time: true
    rate_hz: 25.0
    cutoff_hz: 10.0
    velocity_source: odometry
a1_policy:
  ros__parameters:
    use_sim_time: true
    policy: policies/trot_full
    stale_periods: 3.0
a1_recorder:
  ros__parameters:
    use_sim_time: true
    flush_period: 0.5
