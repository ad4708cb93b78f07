# Does the training method change which feedback a trotting policy relies on? Integrated-gradients importance of
# the demonstration-seeded full-state trot (cloned from a scripted, phase-driven gait, SAC with a cloning term)
# beside the from-scratch ones (the paper's SAC recipe, no demonstrations) and a full-state trot learned from
# scratch by another learner (CrossQ, policies/crossq/): key states at 80%, phase share. One policy per method.
# The paper has no such comparison; its policies were all trained from scratch by SAC.
name: trot_training_method
path: rollout
duration: 10.0
episodes: 5
saliency: true
settings:
  - {name: seeded_full, policy: policies/seeded/trot_full}
  - {name: scratch_full_sigma05, policy: policies/scratch/trot_full_sigma05}
  - {name: scratch_full_sigma025, policy: policies/scratch/trot_full}
  - {name: scratch_key_sigma05, policy: policies/scratch/trot_key_sigma05}
  - {name: crossq_full_sigma05, policy: policies/crossq/trot_full_sigma05}
scenarios:
  - {name: flat}
