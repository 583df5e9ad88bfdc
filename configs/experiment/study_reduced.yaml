# The study (configs/experiment/study.yaml: paper Figs. 3-8 on the hole-search tasks) under the
# reduced protocol this repository's 2-core machine can run, declared here so that every figure
# and table made from it says so:
#   - 1.5e4 frames per learning curve and transfer source (the paper: 1e5), 1e4 per re-train and
#     from-scratch run on a transfer's target (the paper: 5e4);
#   - evaluation every 1e3 frames on 10 fixed episodes per seed (study: 20);
#   - adInfoHRL, like DDPG / TD3 / AAC, acts at random for its first 1e3 frames (its official
#     code: 1e4, half of this budget).
# Everything else -- 400-300 networks, algorithms, tasks, settings, 5 seeds, observation scales,
# zero-initialised actor outputs -- is the study's. Smaller networks were tried first and
# dropped: at 64-64, TD3 and DDPG on search_single lost the controller's 40-80% within 1e3
# frames of learning and 8 of 10 seeds stayed at or near 0% up to 2e4 frames (docs/RESULTS.md,
# "Protocol"), while at 400-300 TD3 recovers to 80% by 8e3 frames. Whether 1.5e4 frames is
# enough is measured, not assumed: the report's "settled" column and the claims' `retention`
# say which curves have settled. Cost (measured, docs/RESULTS.md): see "What was run".
#   aac-rl suite experiment=study_reduced 'experiment.settings=[f05_c1]' 'experiment.transfer_modes=[test]' jobs=2
#   aac-rl plot suite_dir=results/study_reduced
defaults:
  - study
  - _self_
name: study_reduced
description: >-
  The study (paper Figs. 3-8 on the hole-search tasks) under a reduced protocol: 400-300
  networks, 1.5e4 frames per curve (transfers: 1e4 on the target), evaluation every 1e3 frames
  on 10 fixed episodes per seed, 5 seeds; DDPG, TD3, AAC (K = 2, 3, 5, 10; K = 5 also with target-critic
  snapshots) and adInfoHRL (O = 2, 4, 6; O = 4 also as its official code ran).
frames: 15000
transfer_frames: 10000
overrides:
  - algo.observation_scale=[2,2,20,5,5,5,5,5,10,0.2,0.2,0.2]
  - algo.actor_last_layer_init=0
  - algo.init_random_frames=1000
  - eval_episodes=10
