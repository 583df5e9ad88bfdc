# The study's two-peg panel (paper Fig. 4(a): search_dual at friction 0.5 / clearance 1 mm) at
# the paper's 1e5 frames per curve, everything else as in study_reduced.yaml -- so the first
# 1.5e4 frames of each curve are the reduced protocol's curve, seed for seed, when the seeds
# train in the same populations (nothing the trainer does before a frame depends on the run's
# total frames; a member's random streams depend on its population: docs/training.md), and
# the 8.5e4 frames after them say whether the reduced protocol stopped before the curves
# settled and whether its ranking holds. A population of 5 TD3 seeds took 2.2 h of one core
# here (three to four processes on two cores), AAC K = 5 as populations of 3 + 2 seeds 1.7 +
# 1.2 h (online snapshots 1.8 + 1.3 h); the whole panel (11 algorithms, 55 runs) ~35 h. Run
# here for TD3 and both AAC K = 5 variants (docs/RESULTS.md, "At the paper's 1e5 frames", has
# the commands):
#   aac-rl suite experiment=study_paper_frames 'algorithms=[td3]'
#   aac-rl plot suite_dir=results/study_paper_frames experiment=study_paper_frames 'algorithms=[td3,aac_k5,aac_k5_target]'
defaults:
  - study_reduced
  - _self_
name: study_paper_frames
description: >-
  The study's two-peg panel (paper Fig. 4(a), search_dual at f05_c1) at the paper's protocol:
  400-300 networks, 1e5 frames per curve, evaluation every 1e3 frames on 10 fixed episodes per
  seed, 5 seeds, 1e3 random-action frames; no transfers.
frames: 100000
tasks: [search_dual]
settings: [f05_c1]
transfers: []
# Only TD3 and the two AAC K = 5 variants run at this budget: the claims compare them with TD3
# (the study's own claims need DDPG and the other K, "not judged" here).
claims:
  - name: aac_faster_than_td3
    text: "AAC K = 5 (online-critic snapshots, paper text) learns in fewer frames than TD3"
    better: [aac_k5]
    than: [td3]
    score: auc
  - name: aac_higher_than_td3
    text: "AAC K = 5 (online-critic snapshots, paper text) ends higher than TD3"
    better: [aac_k5]
    than: [td3]
    score: final
  - name: aac_stabler_than_td3
    text: "AAC K = 5 (online-critic snapshots, paper text) is stabler than TD3"
    better: [aac_k5]
    than: [td3]
    score: retention
  - name: aac_target_faster_than_td3
    text: "AAC K = 5 with target snapshots learns in fewer frames than TD3"
    better: [aac_k5_target]
    than: [td3]
    score: auc
  - name: aac_target_higher_than_td3
    text: "AAC K = 5 with target snapshots ends higher than TD3"
    better: [aac_k5_target]
    than: [td3]
    score: final
  - name: aac_target_stabler_than_td3
    text: "AAC K = 5 with target snapshots is stabler than TD3"
    better: [aac_k5_target]
    than: [td3]
    score: retention
