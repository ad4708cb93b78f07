# From-scratch family: performance and robustness in the paper's perturbations. The key-state trot is the first
# from scratch to meet the trot criterion; its run's critics saw the full state and its reward measured velocity in
# the initial heading (policies/scratch/trot_key_initial_full_critics_sigma05/README.md, docs/deviations.md). The
# full-state trot is the run with the same frame (session 27), so the two differ only in what the actor sees (the
# full-state run's critics see the full state too); until session 27 it was trot_full_sigma05, trained in the
# current heading, which the irrelevant-state trot below still is (so irrelevant against full now differs in the
# frame too). The plain key-state run turns off its start direction (policies/scratch/trot_key_sigma05);
# the irrelevant-state trot is the paper's control (the irrelevant set: foot position, base position, foot contact,
# joint torque and velocity, with the phase).
name: scratch_trot_robustness
path: rollout
duration: 10.0
episodes: 10
baseline: full
settings:
  - {name: full, policy: policies/scratch/trot_full_initial_sigma05}
  - {name: key, policy: policies/scratch/trot_key_initial_full_critics_sigma05}
  - {name: irrelevant, policy: policies/scratch/trot_irrelevant}
  - {name: open_loop_full, open_loop_of: full}   # two gait periods of its targets, replayed
  - {name: open_loop_key, open_loop_of: key}
scenarios:
  - {name: flat}
  - {name: box_above, sim: {box_attack: {enabled: true, direction: above}}}   # 10 kg, 11 m/s, from 1 m
  - {name: rubble, sim: {scenario: rubble, rubble_area: [0.8, 0.5]}}  # 200 cubes of 3 cm over 0.8 m x 0.5 m (the paper's patch)
  - {name: sensor_noise, sim: {noise: {enabled: true}}}
  - {name: mass_plus_10, sim: {mass_scale: 1.1}}
  - {name: mass_minus_10, sim: {mass_scale: 0.9}}
  - {name: kp_plus_10, sim: {kp_scale: 1.1}}
  - {name: kp_minus_10, sim: {kp_scale: 0.9}}
