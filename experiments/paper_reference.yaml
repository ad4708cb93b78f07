# The paper's headline figures (Yu, Yang et al., "Identifying important sensory feedback for learning locomotion
# skills", Nature Machine Intelligence 2023), read by experiments/paper.py for the reproduction page.
key_share: 0.80            # the key states carry about 80% of the importance (the selection rule's threshold)
phase_share:               # share of the importance carried by the phase vector
  trot: 0.28
  bound: 0.38
key_vs_full_s_key:         # s_key (mean over the five task metrics of key / full): key-state policy against full-state
  recovery: 0.947
  trot: 0.991
  bound: 0.937
irrelevant_forward_velocity:  # forward velocity of the irrelevant-state policy, as a share of the full-state one's
  trot: 0.117
  bound: 0.059
box_s_key:                 # s_key under the box attack
  recovery: 1.011
  trot: 1.006
  bound: 0.974
rubble_s_key:              # s_key on rubble
  recovery: 0.968
  trot: 1.013
  bound: 0.961
key_forward_velocity:      # m/s, key-state pacing and galloping policies
  pace: 0.46
  gallop: 1.57
