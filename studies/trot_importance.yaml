# Which feedback states a trotting policy relies on: integrated-gradients importance per episode,
# box plots across runs, key states at 80%. The paper analysed 12 policies per skill; list every
# trained full-state seed here (seeds 0-2 of the shipped recipe so far).
name: trot_importance
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: full_s0, policy: policies/seeded/trot_full}
  - {name: full_s1, policy: policies/seeded/trot_full_s1}
  - {name: full_s2, policy: policies/seeded/trot_full_s2}
scenarios:
  - {name: flat}
