# Hole search on one, two and three pegs, the Cartesian end effector's tasks with headroom
# (docs/envs.md, "Presets with headroom (Cartesian end effector)"). The fixture lies up to
# +-3.5, +-4 and +-4.25 mm off its nominal position (configs/env/search_{single,dual,triple}.yaml),
# beyond the chamfers' reach, so the PD force controller alone inserts in 56-60% of the runs'
# evaluation episodes (pooled over the 5 seeds; 30-90% per seed; 47-51% of 160 independent ones). The action adds to the controller (paper eq. 7);
# the actor starts as exactly the controller (zero output layer) and reads the observation in
# units of order one (hole_search's scales). DDPG, TD3 and AAC (K = 5), 5 seeds, 1e5 frames:
# TD3 pilots (seed 0) cleared the baseline by 20+ points at 8e3 (single, dual) and settled at
# 90-100% by 4.9e4 frames (triple). Roughly 15-20 h on 2 cores (extrapolated, not measured);
# 'experiment.frames=50000' first and extend later to spend less.
#   aac-rl suite experiment=search_pegs jobs=2
#   aac-rl plot suite_dir=suites/search_pegs
name: search_pegs
description: >-
  DDPG, TD3 and AAC (K = 5) on single, dual and triple pegs with the fixture up to 3.5-4.25 mm
  off its nominal position (the PD controller alone inserts in 56-60% of the evaluation
  episodes), additive residual, zero-initialised actor output, 5 seeds, 1e5 frames.
algorithms:
  ddpg: [algo=ddpg]
  td3: [algo=td3]
  aac_k5: [algo=aac, algo.num_snapshots=5]
tasks: [search_single, search_dual, search_triple]
settings: [f05_c1]
seeds: [0, 1, 2, 3, 4]
frames: 100000
overrides:
  - algo.observation_scale=[2,2,20,5,5,5,5,5,10,0.2,0.2,0.2]
  - algo.actor_last_layer_init=0
  - eval_episodes=20
