"""Experiment suites: grids of training runs and transfers, run in parallel, and their report.

    aac-rl suite experiment=paper_curves jobs=2      run (or continue) a grid of runs
    aac-rl plot suite_dir=suites/paper_curves        learning curves, transfers, results table

From Python (each module is one concept, imported on its own so that ``aac-rl --help`` does not
pay for torch and matplotlib)::

    from aac_rl.experiments.spec import SuiteSpec, SuiteConfig   # a validated preset
    from aac_rl.experiments.grid import expand                   # its runs and their folders
    from aac_rl.experiments.runner import run_suite              # run what is unfinished
    from aac_rl.experiments.archive import keep_run              # the kept results folder
    from aac_rl.experiments.report import ReportConfig, make_report
    from aac_rl.experiments.stats import interval_estimate, improvement_estimate   # rliable
"""
