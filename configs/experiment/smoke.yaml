# The whole pipeline in a few minutes on 2 cores (it runs in the tests): two algorithms, two
# seeds, learning curves on one task, one transfer (tested, re-trained, from scratch), tiny
# networks, short episodes, one update per 4 frames. 16 runs, 3200 frames in all. The numbers
# mean nothing.
#   aac-rl suite experiment=smoke && aac-rl plot suite_dir=suites/smoke
name: smoke
description: >-
  Smoke test of aac-rl suite / plot: TD3 and AAC (K = 2), single peg, 2 seeds, 400 frames,
  one transfer (single -> dual, 200 frames). Not a result.
algorithms:
  td3: [algo=td3]
  aac_k2: [algo=aac, algo.num_snapshots=2]
tasks: [single]
settings: [f05_c1]
seeds: [0, 1]
frames: 400
transfer_frames: 200
transfer_modes: [test, retrain]   # [test]: the tests alone (a re-train costs two runs per seed)
transfers:
  # Its re-trains let the source policy collect half their frames before the first update.
  - {name: single_to_dual, source: {task: single, setting: f05_c1}, target: {task: dual, setting: f05_c1}, retrain_overrides: [transfer_learning_starts=100]}
overrides:
  - env.episode_steps=40         # the residual controller inserts in ~30 steps
  - algo.hidden_sizes=[32,32]
  - algo.batch_size=32
  - algo.init_random_frames=50
  - frames_per_batch=10
  - utd_ratio=0.25
  - eval_every=100
  - eval_episodes=2
  - checkpoint_every=100
  - buffer_size=10000
  - logger=none
