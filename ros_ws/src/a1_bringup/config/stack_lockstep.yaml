# The A1 stack in lockstep: deterministic, as fast as the CPU allows (a1-stack run / ros2 launch).
# Node keys are /**/name, so the file configures the graph in any namespace (--namespace, namespace:=).
# Sensors are sampled at 500 Hz; in lockstep each control period's samples travel as one
# /a1/sensor_samples message and the sensor topics carry the control instant's sample.
/**/a1_sim:
  ros__parameters:
    mode: lockstep
    publish_rate_hz: 500.0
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
