"""Zero-residual baseline of a suite preset on the trainer's own evaluation episodes.

For every task of the preset, the PD controller alone (the zero residual, which is also the
untrained zero-initialised actor) plays the evaluation episodes the trainer would evaluate each
seed's run on (``evaluate_batched`` on ``episode_seeds(seed + EVAL_SEED_OFFSET, E)``), and the
success rate per seed and pooled over seeds is printed.

    python benchmarks/eval_baseline.py --experiment search_pegs
"""

from __future__ import annotations

import argparse

from omegaconf import OmegaConf

from aac_rl.envs import ScriptedInsertion, make_batched_env
from aac_rl.experiments.grid import expand
from aac_rl.experiments.spec import SuiteSpec
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.evaluation import episode_seeds, evaluate_batched
from aac_rl.train.trainer import EVAL_SEED_OFFSET


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="search_pegs", help="a configs/experiment preset")
    args = parser.parse_args()
    cfg = load_config("suite", [f"experiment={args.experiment}"])
    spec = SuiteSpec.from_dict(OmegaConf.to_container(cfg.experiment, resolve=True))
    first_algorithm = next(iter(spec.algorithms))
    for task in spec.tasks:
        for setting in spec.settings:
            runs = [Experiment.from_config(load_config("train", job.overrides))
                    for job in expand(spec)
                    if job.algorithm == first_algorithm and job.condition.task == task
                    and job.condition.setting == setting]
            first = runs[0]
            seeds = [run.run.seed + EVAL_SEED_OFFSET for run in runs]
            env = make_batched_env(first.env, randomization=first.randomization,
                                   seeds=episode_seeds(seeds, first.run.eval_episodes))
            results = evaluate_batched(env, ScriptedInsertion(first.env), seeds=seeds,
                                       max_steps=first.env.episode_steps)
            env.close()
            rates = [result.success_rate for result in results]
            print(f"{task} {setting}: success per seed "
                  f"{', '.join(f'{100 * r:.0f}%' for r in rates)}; pooled "
                  f"{100 * sum(rates) / len(rates):.0f}% of {len(rates)} x "
                  f"{first.run.eval_episodes} episodes")


if __name__ == "__main__":
    main()
