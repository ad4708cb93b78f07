# From-scratch family: balance recovery in the paper's perturbations.
name: scratch_recovery_robustness
path: rollout
duration: 10.0
episodes: 10
baseline: full
settings:
  - {name: full, policy: policies/scratch/recovery_full}
  - {name: key, policy: policies/scratch/recovery_key}   # joint position and gravity vector; does not stand up yet
  # open loop: the first two gait periods (0.96 s) of the policy's own stand-up from the same pose, replayed cyclically
  - {name: open_loop_full, open_loop_of: full, open_loop_start: 0.0}
  - {name: open_loop_key, open_loop_of: key, open_loop_start: 0.0}
scenarios:
  - {name: flat}
  - {name: box_right, sim: {box_attack: {enabled: true, direction: right}}}
  - {name: rubble, sim: {scenario: rubble}}   # 0.8 m x 0.8 m (SimConfig default, the paper's patch for recovery)
  - {name: sensor_noise, sim: {noise: {enabled: true}}}
  - {name: mass_plus_10, sim: {mass_scale: 1.1}}
  - {name: mass_minus_10, sim: {mass_scale: 0.9}}
  - {name: kp_plus_10, sim: {kp_scale: 1.1}}
  - {name: kp_minus_10, sim: {kp_scale: 0.9}}
