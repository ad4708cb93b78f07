# Which feedback states a balance-recovery policy relies on (episodes cycle through lying on its back, left and
# right side). Seeds 0-2 of the shipped recipe (cloned from the self-righting script, training/README.md).
name: recovery_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: full_s0, policy: policies/seeded/recovery_full}
  - {name: full_s1, policy: policies/seeded/recovery_full_s1}
  - {name: full_s2, policy: policies/seeded/recovery_full_s2}
scenarios:
  - {name: flat}
