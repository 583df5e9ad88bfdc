# aac-rl plot: figures and the results table of a suite folder.
#   aac-rl plot suite_dir=suites/paper_curves
#   aac-rl plot suite_dir=suites/smoke output_dir=docs/figures 'metrics=[eval/success_rate]'
#   aac-rl plot suite_dir=results/study_reduced experiment=study_reduced 'experiment.transfers=[]'
# A suite folder's suite.json is the spec of the last `aac-rl suite` run in it; a suite run in
# parts (trimmed on the command line) is reported as a whole by naming the preset, with the same
# overrides, in `experiment` (its runs that have not run show as such).
defaults:
  - experiment: null
  - _self_

algorithms: null           # report only these of the suite's algorithms, e.g. '[td3,aac_k5]' (null: all)
# The keys below are those of aac_rl.experiments.ReportConfig.
suite_dir: ???
output_dir: null           # default: <suite_dir>/report
max_frames: null           # use evaluations up to this many frames only (compare at an equal budget)
metrics: [eval/mean_return, eval/success_rate]   # one figure per metric (the paper plots the return)
success_threshold: 0.8     # frames to reach this success rate = sample efficiency
final_window: 5            # a seed's final score = mean of its last this-many evaluations
bootstrap_resamples: 2000  # percentile bootstrap of the interquartile mean, over seeds
confidence: 0.95
seed: 0                    # bootstrap seed: the table is reproducible
bootstrap_unit: run        # what a resample draws: run (rliable's stratified bootstrap: each run of each
                           # setting on its own) or seed (a seed's runs in all pooled settings together,
                           # for settings run with the same seeds whose outcomes follow the seed)
