name: recovery_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: full_s0, policy: policies/recovery_full}
scenarios:
  - {name: flat}
