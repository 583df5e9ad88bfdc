# A single-peg task with headroom (docs/RESULTS.md, "Hole search"): the hole lies up to ±3 mm
# off its nominal position, beyond the 2.5 mm the chamfer can guide the peg from, so the PD
# force controller alone inserts in about half the episodes (77.5% of 40; 50-60% of each
# seed's 20 evaluation episodes). The action adds to the controller (paper eq. 7, residual_additive), so
# a policy can search sideways; the actor starts as exactly the controller (zero output layer)
# and reads the observation in units of order one (fixed scales: mm / 2, depth / 20 mm,
# deg / 5, N / 5, Fz / 10, Nm / 0.2). DDPG, TD3 and AAC (K = 5), 5 seeds, 4e4 frames: a TD3 pilot
# reached 100% success at 1.1e4 frames. 1.7 h on 2 cores (measured, docs/RESULTS.md).
#   aac-rl suite experiment=hole_search jobs=2
#   aac-rl plot suite_dir=suites/hole_search
name: hole_search
description: >-
  DDPG, TD3 and AAC (K = 5) on the single peg with ±3 mm hole position noise (the PD
  controller alone inserts about half the time), additive residual, 5 seeds, 4e4 frames.
algorithms:
  ddpg: [algo=ddpg]
  td3: [algo=td3]
  aac_k5: [algo=aac, algo.num_snapshots=5]
tasks: [single]
settings: [f05_c1]
seeds: [0, 1, 2, 3, 4]
frames: 40000
overrides:
  - env.action_mode=residual_additive
  - env.hole_noise_mm=3
  - algo.observation_scale=[2,2,20,5,5,5,5,5,10,0.2,0.2,0.2]
  - algo.actor_last_layer_init=0
  - eval_episodes=20
