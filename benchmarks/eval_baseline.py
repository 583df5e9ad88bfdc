"""Zero-residual baseline of a suite preset on the trainer's own evaluation episodes.

For every task and setting of the preset, the PD controller alone (the zero residual, which is
also the untrained zero-initialised actor) plays the evaluation episodes the trainer evaluates
each seed's run on (:func:`aac_rl.train.baseline.scripted_baseline`); the success rate per seed
and pooled over the seeds is printed.

    python benchmarks/eval_baseline.py --experiment search_pegs
    python benchmarks/eval_baseline.py --experiment study_reduced 'experiment.tasks=[search_single]'
"""

from __future__ import annotations

import argparse

from omegaconf import OmegaConf

from aac_rl.experiments.grid import expand
from aac_rl.experiments.spec import SuiteSpec
from aac_rl.train.baseline import scripted_baseline
from aac_rl.train.config import Experiment, load_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="search_pegs", help="a configs/experiment preset")
    parser.add_argument("overrides", nargs="*",
                        help="suite overrides, e.g. 'experiment.tasks=[search_single]'")
    args = parser.parse_args()
    cfg = load_config("suite", [f"experiment={args.experiment}", *args.overrides])
    spec = SuiteSpec.from_dict(OmegaConf.to_container(cfg.experiment, resolve=True))
    first_algorithm = next(iter(spec.algorithms))
    for task in spec.tasks:
        for setting in spec.settings:
            runs = [Experiment.from_config(load_config("train", job.overrides))
                    for job in expand(spec)
                    if job.kind == "train" and job.algorithm == first_algorithm
                    and job.condition.task == task
                    and job.condition.setting == setting]
            rates = [result.success_rate for result in scripted_baseline(runs)]
            print(f"{task} {setting}: success per seed "
                  f"{', '.join(f'{100 * r:.0f}%' for r in rates)}; pooled "
                  f"{100 * sum(rates) / len(rates):.0f}% of {len(rates)} x "
                  f"{runs[0].run.eval_episodes} episodes")


if __name__ == "__main__":
    main()
