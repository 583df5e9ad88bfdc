# The paper's study (Figs. 3-8) on tasks with headroom. Learning curves (Figs. 3-5: DDPG, TD3,
# AAC K = 2/3/5/10; adInfoHRL O = 2/4/6) on the hole-search presets for one, two and three pegs
# (configs/env/search_*.yaml; at f05_c1 the PD controller alone inserts in 56-60% of the runs'
# evaluation episodes, docs/envs.md) at the paper's three contact settings, 5 seeds, 1e5 frames,
# evaluated every 1e3 frames on 20 fixed episodes. Beside the paper's variants, the two readings
# the first study left open: AAC with snapshots of the target critic (the authors' code;
# `aac_k5` snapshots the online critic, the paper's text) and adInfoHRL as its official code
# ran (algo=adinfohrl_authors_code, docs/hrl.md): 11 algorithms x 3 tasks x 3 settings x 5 seeds
# = 495 runs. Transfers (Figs. 6-8): policies trained at f05_c1 tested and re-trained (5e4
# frames) at clearance 0.5 mm, at friction 1.0 and on more pegs, for DDPG, TD3, AAC K = 5
# (both snapshot sources) and adInfoHRL O = 4: 350 more; their from-scratch baselines are the
# first 5e4 frames of the learning curves on the targets. The seeds of
# each (algorithm, task, setting) train as one population. Every actor's output layer starts
# at zero (the untrained policy is the controller, the baseline all curves start from) --
# adinfohrl_o4_authors' option heads too, in place of the official U(+-3e-3); its critic and
# option network keep U(+-3e-3).
# The controller alone on the runs' evaluation episodes (pooled over the 5 seeds; measured with
# `python benchmarks/eval_baseline.py --experiment study`): single 58 / 51 / 58%, dual
# 56 / 48 / 54%, triple 60 / 50 / 57% at f05_c1 / f05_c05 / f10_c1 -- every panel has headroom.
# A transfer source keeps its trained networks in the results folder (networks.pt: 1-4 MB per
# seed at 400-300; 75 sources ~150 MB). The reduced protocol this repository ran is
# study_reduced.yaml. Order: the f05_c1 curves first ('experiment.settings=[f05_c1]'
# 'experiment.transfers=[]', 165 runs), then the transfers, then the other two settings.
#   aac-rl suite experiment=study 'experiment.settings=[f05_c1]' 'experiment.transfers=[]' jobs=2
#   aac-rl plot suite_dir=results/study
name: study
description: >-
  Paper Figs. 3-7 on tasks with headroom: DDPG, TD3, AAC (K = 2, 3, 5, 10; K = 5 also with
  target-critic snapshots) and adInfoHRL (O = 2, 4, 6; O = 4 also as its official code ran) on
  the hole-search single, dual and triple tasks at the paper's three contact settings, and
  their transfers (clearance 0.5 mm, friction 1.0, more pegs); 5 seeds, 1e5 frames, transfers
  5e4.
algorithms:
  ddpg: [algo=ddpg]
  td3: [algo=td3]
  aac_k2: [algo=aac, algo.num_snapshots=2]
  aac_k3: [algo=aac, algo.num_snapshots=3]
  aac_k5: [algo=aac, algo.num_snapshots=5]
  aac_k10: [algo=aac, algo.num_snapshots=10]
  aac_k5_target: [algo=aac, algo.num_snapshots=5, algo.snapshot_source=target]
  adinfohrl_o2: [algo=adinfohrl, algo.num_options=2]
  adinfohrl_o4: [algo=adinfohrl, algo.num_options=4]
  adinfohrl_o6: [algo=adinfohrl, algo.num_options=6]
  adinfohrl_o4_authors: [algo=adinfohrl_authors_code, algo.num_options=4]
tasks: [search_single, search_dual, search_triple]
settings: [f05_c1, f05_c05, f10_c1]
seeds: [0, 1, 2, 3, 4]
frames: 100000
transfer_frames: 50000
transfer_modes: [test, retrain]   # [test]: the tests alone (a re-train costs a training run per seed)
transfers:
  # Figs. 6(b,c) and 7(b,c): dual and triple, trained at f05_c1.
  - {name: dual_clearance, figure: dual, algorithms: &transferred [ddpg, td3, aac_k5, aac_k5_target, adinfohrl_o4], source: {task: search_dual, setting: f05_c1}, target: {task: search_dual, setting: f05_c05}}
  - {name: dual_friction, figure: dual, algorithms: *transferred, source: {task: search_dual, setting: f05_c1}, target: {task: search_dual, setting: f10_c1}}
  - {name: triple_clearance, figure: triple, algorithms: *transferred, source: {task: search_triple, setting: f05_c1}, target: {task: search_triple, setting: f05_c05}}
  - {name: triple_friction, figure: triple, algorithms: *transferred, source: {task: search_triple, setting: f05_c1}, target: {task: search_triple, setting: f10_c1}}
  # Fig. 8: more pegs, same contact setting.
  - {name: single_to_dual, figure: pegs, algorithms: *transferred, source: {task: search_single, setting: f05_c1}, target: {task: search_dual, setting: f05_c1}}
  - {name: dual_to_triple, figure: pegs, algorithms: *transferred, source: {task: search_dual, setting: f05_c1}, target: {task: search_triple, setting: f05_c1}}
  - {name: single_to_triple, figure: pegs, algorithms: *transferred, source: {task: search_single, setting: f05_c1}, target: {task: search_triple, setting: f05_c1}}
overrides:
  - algo.observation_scale=[2,2,20,5,5,5,5,5,10,0.2,0.2,0.2]
  - algo.actor_last_layer_init=0
  - eval_episodes=20
claims:
  # Paper Sec. 5.1, Figs. 3-5: Actor-Average-Critic against TD3 and DDPG.
  - name: aac_sample_efficiency
    text: "AAC (K = 2, 3, 5, 10) learns to insert in fewer frames than TD3 and DDPG (paper Figs. 3-5)"
    better: [aac_k2, aac_k3, aac_k5, aac_k10]
    than: [td3, ddpg]
    score: auc
  - name: aac_final_success
    text: "AAC ends with a higher success rate than TD3 and DDPG (paper Figs. 3-5)"
    better: [aac_k2, aac_k3, aac_k5, aac_k10]
    than: [td3, ddpg]
    score: final
  - name: aac_stability
    text: "AAC is stabler than TD3 and DDPG: it loses less of what it has learnt (paper Sec. 5.1, Figs. 3-5)"
    better: [aac_k2, aac_k3, aac_k5, aac_k10]
    than: [td3, ddpg]
    score: retention
  - name: aac_advantage_grows_with_pegs
    text: "AAC's advantage in sample efficiency grows from one to three pegs (paper Sec. 5.1)"
    better: [aac_k2, aac_k3, aac_k5, aac_k10]
    than: [td3, ddpg]
    score: auc
    tasks: [search_single, search_dual, search_triple]
    trend: true
  # The same two claims for AAC as the authors' code runs it (snapshots of the target critic).
  - name: aac_target_snapshots_sample_efficiency
    text: "AAC with target-critic snapshots (the authors' code, K = 5) learns to insert in fewer frames than TD3 and DDPG"
    better: [aac_k5_target]
    than: [td3, ddpg]
    score: auc
  - name: aac_target_snapshots_stability
    text: "AAC with target-critic snapshots (the authors' code, K = 5) is stabler than TD3 and DDPG"
    better: [aac_k5_target]
    than: [td3, ddpg]
    score: retention
  # Paper Sec. 5.2, Figs. 6-8: adInfoHRL under harder contact and more pegs.
  # One claim per contact setting, so that each is judged as soon as its curves are in.
  - name: adinfohrl_smaller_clearance
    text: "adInfoHRL (O = 2, 4, 6) learns faster than DDPG, TD3 and AAC at the smaller clearance, 0.5 mm (paper Figs. 6(a), 7(a))"
    better: [adinfohrl_o2, adinfohrl_o4, adinfohrl_o6]
    than: [ddpg, td3, aac_k5]
    score: auc
    tasks: [search_dual, search_triple]
    settings: [f05_c05]
  - name: adinfohrl_higher_friction
    text: "adInfoHRL (O = 2, 4, 6) learns faster than DDPG, TD3 and AAC at the higher friction, 1.0 (paper Figs. 6(a), 7(a))"
    better: [adinfohrl_o2, adinfohrl_o4, adinfohrl_o6]
    than: [ddpg, td3, aac_k5]
    score: auc
    tasks: [search_dual, search_triple]
    settings: [f10_c1]
  - name: adinfohrl_transfer_tested
    text: "adInfoHRL's policy transfers to a smaller clearance, a higher friction and more pegs better than DDPG's, TD3's and AAC's, tested as it is (paper Figs. 6-8)"
    better: [adinfohrl_o4]
    than: [ddpg, td3, aac_k5]
    score: final
    mode: test
  - name: adinfohrl_transfer_retrained
    text: "Re-trained on the new task, adInfoHRL's transferred policy learns faster than DDPG's, TD3's and AAC's (paper Figs. 6-8)"
    better: [adinfohrl_o4]
    than: [ddpg, td3, aac_k5]
    score: auc
    mode: retrain
  # What a transfer is for: does starting from the trained policy beat starting afresh?
  - name: transfer_beats_scratch
    text: "A transferred policy re-trained on the new task learns faster than the same algorithm from scratch (paper Figs. 6-8: re-trained beside from-scratch curves)"
    better: *transferred
    than: *transferred
    score: auc
    mode: retrain
    than_mode: scratch
