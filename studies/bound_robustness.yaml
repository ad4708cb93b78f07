# Bounding: full-state and key-state policies (same recipe) in the paper's box and rubble tests.
name: bound_robustness
path: rollout
duration: 10.0
episodes: 6
baseline: full
settings:
  - {name: full, policy: policies/bound_full}
  - {name: key, policy: policies/bound_key}
scenarios:
  - {name: flat}
  - {name: box_above, sim: {box_attack: {enabled: true, direction: above}}}   # 10 kg, 11 m/s, from 1 m
  - {name: rubble, sim: {scenario: rubble}}                                  # 200 cubes of 3 cm
