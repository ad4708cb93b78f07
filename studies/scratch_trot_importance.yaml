# From-scratch family (SAC with the paper's recipe, no demonstrations): which feedback states the full-state trot
# relies on. The paper analysed 12 policies per skill; one from-scratch seed is trained so far (policies/scratch/).
name: scratch_trot_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: full_s0, policy: policies/scratch/trot_full_sigma05}
scenarios:
  - {name: flat}
