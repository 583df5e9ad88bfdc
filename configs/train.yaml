# aac-rl train: one training run. Every key below can be overridden on the command line,
#   aac-rl train algo=aac algo.num_snapshots=5 env=dual setting=f05_c05 seed=3
#   aac-rl train algo=td3 'seeds=[0,1,2,3,4]'   # five seeds as one population, one process
# Defaults follow the paper's protocol: 1e5 frames, evaluation every 1e3 frames.
# The full key set of each group (with its defaults) comes from the package's dataclasses:
#   aac-rl train --cfg     prints the composed configuration without running.
defaults:
  - _run
  - algo: aac
  - env: single
  - setting: f05_c1        # friction 0.5, clearance 1 mm (the paper's first setting)
  - logger: csv
  - _self_

output_dir: runs/${algo.algo}_${env.n_pegs}peg_f${env.friction}_c${env.clearance_mm}_${seed_label:${seed},${seeds}}
resume: null               # a run folder: continue a killed run from its last checkpoint
