# Paper Figs. 6-8 (transfer): train at friction 0.5 / clearance 1 mm for 1e5 frames, then test
# the policy and re-train it for 5e4 frames at clearance 0.5 mm, at friction 1.0, and on more
# pegs (single->dual, dual->triple, single->triple); each target also gets a 5e4-frame
# from-scratch baseline. The source runs are the learning-curve runs of paper_curves: give both
# suites one output_dir to train them once.
#   aac-rl suite experiment=paper_transfer jobs=2
#   aac-rl plot suite_dir=suites/paper_transfer
name: paper_transfer
description: >-
  Paper Figs. 6-8: policies trained at friction 0.5 / clearance 1 mm (1e5 frames), tested and
  re-trained (5e4 frames) at clearance 0.5 mm, at friction 1.0 and on more pegs, next to a
  from-scratch baseline; 5 seeds.
algorithms:
  ddpg: [algo=ddpg]
  td3: [algo=td3]
  aac_k5: [algo=aac, algo.num_snapshots=5]
  adinfohrl_o4: [algo=adinfohrl, algo.num_options=4]
seeds: [0, 1, 2, 3, 4]
frames: 100000
transfer_frames: 50000
transfer_modes: [test, retrain]   # [test]: the tests alone (a re-train costs two runs per seed)
transfers:
  # Figs. 6(b,c) and 7(b,c), and the same for the single-peg task: one figure per task.
  - {name: single_clearance, figure: single, source: {task: single, setting: f05_c1}, target: {task: single, setting: f05_c05}}
  - {name: single_friction, figure: single, source: {task: single, setting: f05_c1}, target: {task: single, setting: f10_c1}}
  - {name: dual_clearance, figure: dual, source: {task: dual, setting: f05_c1}, target: {task: dual, setting: f05_c05}}
  - {name: dual_friction, figure: dual, source: {task: dual, setting: f05_c1}, target: {task: dual, setting: f10_c1}}
  - {name: triple_clearance, figure: triple, source: {task: triple, setting: f05_c1}, target: {task: triple, setting: f05_c05}}
  - {name: triple_friction, figure: triple, source: {task: triple, setting: f05_c1}, target: {task: triple, setting: f10_c1}}
  # Fig. 8: more pegs, same contact setting.
  - {name: single_to_dual, figure: pegs, source: {task: single, setting: f05_c1}, target: {task: dual, setting: f05_c1}}
  - {name: dual_to_triple, figure: pegs, source: {task: dual, setting: f05_c1}, target: {task: triple, setting: f05_c1}}
  - {name: single_to_triple, figure: pegs, source: {task: single, setting: f05_c1}, target: {task: triple, setting: f05_c1}}
