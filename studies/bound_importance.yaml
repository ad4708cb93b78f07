# Which feedback states a bounding policy relies on. Full-state seeds 0-2 of one recipe (cloned from the
# searched scripted bound, training/README.md); the paper analysed 12 per skill.
name: bound_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: full_s0, policy: policies/seeded/bound_full}
  - {name: full_s1, policy: policies/seeded/bound_full_s1}
  - {name: full_s2, policy: policies/seeded/bound_full_s2}
scenarios:
  - {name: flat}
