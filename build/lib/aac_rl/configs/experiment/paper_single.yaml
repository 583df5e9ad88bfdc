# The part of the paper that fits a small machine: DDPG, TD3 and AAC (K = 5) on the single-peg
# task at friction 0.5 / clearance 1 mm, 3 seeds, 1e5 frames, and one transfer (to clearance
# 0.5 mm: tested, re-trained for 5e4 frames, and from scratch). 9 + 27 = 36 runs.
#   aac-rl suite experiment=paper_single jobs=2
#   aac-rl plot suite_dir=suites/paper_single
name: paper_single
description: >-
  DDPG, TD3 and AAC (K = 5) on the single-peg task at friction 0.5 / clearance 1 mm, 3 seeds,
  1e5 frames; transfer to clearance 0.5 mm (test, re-train 5e4 frames, from scratch).
algorithms:
  ddpg: [algo=ddpg]
  td3: [algo=td3]
  aac_k5: [algo=aac, algo.num_snapshots=5]
tasks: [single]
settings: [f05_c1]
seeds: [0, 1, 2]
frames: 100000
transfer_frames: 50000
transfers:
  - {name: single_clearance, source: {task: single, setting: f05_c1}, target: {task: single, setting: f05_c05}}
