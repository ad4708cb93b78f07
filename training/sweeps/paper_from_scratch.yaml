# The from-scratch family at the paper's scale, for a machine (or Ray cluster) with the cores for it: twelve
# full-state seeds per skill for the importance study (the paper analysed 12 policies per skill) and three seeds of
# the key and irrelevant layouts for the performance comparison. Each run is the paper recipe with the settings
# the shipped from-scratch policies use (policies/scratch/README.md):
#   trot: the paper's text's velocity scale, 0.5 m/s (docs/velocity_term/)
#   bound: the same scale relative to its 1.0 m/s target, 1.0 m/s (a deviation, docs/deviations.md)
#   recovery: no velocity target
# 2.5M steps per run (for the time a run takes on two cores, see training/README.md, "Throughput").
#   a1-train sweep training/sweeps/paper_from_scratch.yaml --backend ray --ray-address ADDR
recipe: paper
out: runs/paper_from_scratch
runs:
  - {task: trot, states: full, seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11], args: [--overlap, --velocity-sigma, "0.5"]}
  - {task: trot, states: [key, irrelevant], seed: [0, 1, 2], args: [--overlap, --velocity-sigma, "0.5"]}
  - {task: bound, states: full, seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11], args: [--overlap, --velocity-sigma, "1.0"]}
  - {task: bound, states: [key, irrelevant], seed: [0, 1, 2], args: [--overlap, --velocity-sigma, "1.0"]}
  - {task: recovery, states: full, seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11], args: [--overlap]}
  - {task: recovery, states: [key, irrelevant], seed: [0, 1, 2], args: [--overlap]}
