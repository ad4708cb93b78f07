# From-scratch family (SAC with the paper's recipe, no demonstrations): which feedback states the full-state trot
# relies on. The paper analysed 12 policies per skill; two from-scratch full-state trots are trained so far
# (policies/scratch/): full_s1 is seed 0 of the run whose velocity terms are in the episode's initial heading
# (--velocity-frame initial, a deviation: docs/deviations.md), so the two differ in that as well as in their seed.
name: scratch_trot_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: full_s0, policy: policies/scratch/trot_full_sigma05}
  - {name: full_s1, policy: policies/scratch/trot_full_initial_sigma05}
scenarios:
  - {name: flat}
