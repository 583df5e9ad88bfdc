# The part of the paper that fits a small machine (docs/RESULTS.md): DDPG, TD3 and AAC (K = 5) on
# the single-peg task at friction 0.5 / clearance 1 mm, 3 seeds, 1e5 frames, and one transfer (to
# clearance 0.5 mm: tested, re-trained, and from scratch). 9 + 27 = 36 runs.
# The transfer budget is 1e4 frames, not the paper's 5e4: on this task every algorithm has
# converged by ~3e3 frames (docs/RESULTS.md), and 5e4 would cost as much as the curves again
# (experiment.transfer_frames=50000 for the paper's). On 2 cores: ~2.5 h for the curves, ~0.5 h
# for the transfer.
#   aac-rl suite experiment=paper_single jobs=2
#   aac-rl plot suite_dir=suites/paper_single
name: paper_single
description: >-
  DDPG, TD3 and AAC (K = 5) on the single-peg task at friction 0.5 / clearance 1 mm, 3 seeds,
  1e5 frames; transfer to clearance 0.5 mm (test, re-train 1e4 frames, from scratch).
algorithms:
  ddpg: [algo=ddpg]
  td3: [algo=td3]
  aac_k5: [algo=aac, algo.num_snapshots=5]
tasks: [single]
settings: [f05_c1]
seeds: [0, 1, 2]
frames: 100000
transfer_frames: 10000
transfer_modes: [test, retrain]   # [test]: the tests alone (a re-train costs two runs per seed)
transfers:
  - {name: single_clearance, source: {task: single, setting: f05_c1}, target: {task: single, setting: f05_c05}}
