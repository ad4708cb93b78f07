# The paper's circumstance studies for trotting: the same skill trained under one change each, and what each
# policy relies on. Every variant uses the shipped trot_full recipe (training/README.md) plus the change
# (studies/README.md lists the commands); all are analysed on flat ground from the stand.
name: trot_circumstances
path: rollout
duration: 10.0
episodes: 3
saliency: true
settings:
  - {name: baseline, policy: policies/seeded/trot_full}
  - {name: history, policy: policies/seeded/trot_full_hist}        # now, 0.16 s and 0.32 s back
  - {name: normalized_contact, policy: policies/seeded/trot_full_normcontact}   # |F| / (m g) capped to 1, not the sigmoid of |F|
  - {name: rough_terrain, policy: policies/seeded/trot_full_rough}  # trained on 0-3 cm cells; analysed on flat ground
  - {name: gait_1hz, policy: policies/seeded/trot_full_1hz}        # 1.0 s gait period; does not meet the trot criterion
  - {name: gait_5hz, policy: policies/seeded/trot_full_5hz}        # 0.2 s gait period; does not meet the trot criterion
scenarios:
  - {name: flat}
