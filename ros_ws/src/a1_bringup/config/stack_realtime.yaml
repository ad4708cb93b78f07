# The A1 stack in real time: free-running at wall-clock rate, like a robot (a1-stack run / ros2 launch).
# Node keys are /**/name, so the file configures the graph in any namespace (--namespace, namespace:=).
/**/a1_sim:
  ros__parameters:
    mode: realtime
    publish_rate_hz: 500.0
    truth_rate_hz: 25.0   # ground truth once per control period (what the metrics use); /a1/odom at 500 Hz while subscribed
    duration: 10.0
    sim:
      scenario: flat
      seed: 0
    initial_pose:
      height: 0.3
/**/a1_estimator:
  ros__parameters:
    use_sim_time: true
    # filter rate and cutoff, contact model, gait period and velocity source come from the policy's
    # checkpoint (a1-stack sets them; a value here that contradicts the policy is a startup error)
/**/a1_policy:
  ros__parameters:
    use_sim_time: true
    policy: policies/seeded/trot_full
    stale_periods: 3.0
/**/a1_recorder:
  ros__parameters:
    use_sim_time: true
    flush_period: 0.5
