"""The non-learning baseline on exactly the episodes the trainer evaluates a run on.

A task preset "with headroom" is judged against this number: the scripted force controller
(:class:`~aac_rl.envs.ScriptedInsertion`; in the residual action modes the zero residual, which
is also what an actor with a zero-initialised output layer does before its first update),
played on each run's fixed evaluation episodes — the same ``evaluate_batched`` call and seeds as
:func:`~aac_rl.train.trainer.train`, so an evaluation of such an actor before its first update
gives exactly these numbers (tested).
"""

from __future__ import annotations

from collections.abc import Sequence

from aac_rl.envs import ScriptedInsertion, make_batched_env
from aac_rl.train.config import Experiment
from aac_rl.train.evaluation import EvalResult, episode_seeds, evaluate_batched
from aac_rl.train.trainer import EVAL_SEED_OFFSET


def scripted_baseline(runs: Sequence[Experiment]) -> list[EvalResult]:
    """One :class:`EvalResult` per run: the scripted controller on that run's evaluation
    episodes. The runs must share their task (they differ in seed), as a population's do."""
    first = runs[0]
    if any(run.env != first.env or run.randomization != first.randomization for run in runs):
        raise ValueError("scripted_baseline needs runs of one task (env and randomization)")
    seeds = [run.run.seed + EVAL_SEED_OFFSET for run in runs]
    env = make_batched_env(first.env, randomization=first.randomization,
                           seeds=episode_seeds(seeds, first.run.eval_episodes))
    try:
        return evaluate_batched(env, ScriptedInsertion(first.env), seeds=seeds,
                                max_steps=first.env.episode_steps)
    finally:
        env.close()
