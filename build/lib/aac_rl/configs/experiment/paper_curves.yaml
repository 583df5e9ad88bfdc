# Paper Figs. 3-7 (learning curves): every algorithm on every task and setting, 5 seeds, 1e5
# frames, evaluated every 1e3 frames (the trainer's defaults). 9 x 3 x 3 x 5 = 405 runs.
#   aac-rl suite experiment=paper_curves jobs=2
#   aac-rl plot suite_dir=suites/paper_curves
name: paper_curves
description: >-
  Paper Figs. 3-7: DDPG, TD3, AAC (K = 2, 3, 5, 10) and adInfoHRL (O = 2, 4, 6) on the single,
  dual and triple peg-in-hole tasks at the paper's three contact settings; 5 seeds, 1e5 frames.
algorithms:
  ddpg: [algo=ddpg]
  td3: [algo=td3]
  aac_k2: [algo=aac, algo.num_snapshots=2]
  aac_k3: [algo=aac, algo.num_snapshots=3]
  aac_k5: [algo=aac, algo.num_snapshots=5]
  aac_k10: [algo=aac, algo.num_snapshots=10]
  adinfohrl_o2: [algo=adinfohrl, algo.num_options=2]
  adinfohrl_o4: [algo=adinfohrl, algo.num_options=4]
  adinfohrl_o6: [algo=adinfohrl, algo.num_options=6]
tasks: [single, dual, triple]
settings: [f05_c1, f05_c05, f10_c1]
seeds: [0, 1, 2, 3, 4]
frames: 100000
