# Which feedback states a trot relies on, by learner: the same task, layout, reward and velocity scale, learned from
# scratch by SAC (the paper's recipe) and by CrossQ (policies/crossq/; docs/recipe_comparison/ compares their
# learning). One seed each so far, so a difference here is between two policies, not yet between two learners.
name: trot_learner_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: sac_full, policy: policies/scratch/trot_full_sigma05}
  - {name: crossq_full, policy: policies/crossq/trot_full_sigma05}
scenarios:
  - {name: flat}
