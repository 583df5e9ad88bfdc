# aac-rl suite: a grid of training runs, their transfers, and the from-scratch baselines.
#   aac-rl suite experiment=paper_curves jobs=2                 all of paper Figs. 3-7
#   aac-rl suite experiment=paper_transfer jobs=2               paper Figs. 6-8 (transfers)
#   aac-rl suite experiment=smoke                               the whole pipeline in minutes
#   aac-rl suite experiment=paper_curves dry_run=true           list the runs and their state
#   aac-rl suite experiment=paper_curves 'algorithms=[aac_k5]'  one algorithm's part of it
#   aac-rl suite experiment=paper_curves backend=ray ray_address=auto jobs=64
# Re-running the same command skips finished runs and resumes interrupted ones. Any key of the
# preset can be overridden: 'experiment.seeds=[0,1,2]' experiment.frames=20000 ...
# Finished runs' small artefacts are copied to results_dir (commit it): a later session's suite
# skips the runs found there even when output_dir is gone (docs/experiments.md, "Results").
defaults:
  - experiment: smoke
  - _self_

algorithms: null           # run only these of the preset's algorithms, e.g. '[td3,aac_k5]' (null: all)
# The keys below are those of aac_rl.experiments.SuiteConfig.
output_dir: suites/${experiment.name}
results_dir: results/${experiment.name}   # kept results (git-tracked); null keeps nothing
jobs: 2                    # runs in flight at once (worker processes, or Ray tasks)
backend: local             # local (process pool on this machine) | ray (pip install 'ray[default]')
ray_address: null          # ray.init(address=...): auto joins a running cluster, null starts one
threads_per_job: 1         # torch threads per job (and CPUs per Ray task)
population_size: 10        # runs differing only in seed train as one population (1: one per job)
keep_checkpoints: true     # false: a finished run's checkpoints and replay buffer are deleted (it can't be extended)
dry_run: false             # list the planned runs and their state; run nothing
