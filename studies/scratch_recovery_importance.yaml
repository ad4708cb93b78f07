# From-scratch family (SAC with the paper's recipe, no demonstrations): which feedback states balance recovery
# relies on. One from-scratch seed so far.
name: scratch_recovery_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: full_s0, policy: policies/scratch/recovery_full}
scenarios:
  - {name: flat}
