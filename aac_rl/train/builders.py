"""Small builders that turn an :class:`Experiment` into TorchRL objects (env, agent, buffer,
logger), in the spirit of TorchRL's ``sota-implementations/*/utils.py``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import torch
from torchrl.envs import EnvBase
from torchrl.record.loggers import Logger, get_logger

from aac_rl.agents import Agent, PopulationAgent, make_actor_critic_agent
from aac_rl.agents.population_of_one import PopulationOfOne
from aac_rl.envs import PegInHoleConfig, RandomizationConfig, make_batched_env, make_env
from aac_rl.hrl import AdInfoHRLConfig, make_adinfohrl_agent
from aac_rl.train.config import AlgorithmConfig, LoggerConfig
from aac_rl.train.evaluation import episode_seeds


def make_agent(
    config: AlgorithmConfig,
    env: EnvBase,
    device: str = "cpu",
    seeds: Sequence[int] | None = None,
    weights_seeds: Sequence[int] | None = None,
) -> PopulationAgent:
    """The agent of a population, one run per seed (``None``: one run, initialised from the
    global generator as it stands). ``env`` is one member's env.

    ``weights_seeds`` (default: ``seeds``): run ``n`` draws its initial weights under
    ``weights_seeds[n]``, and the global generator is left where a build under ``seeds``
    leaves it, so that whatever is drawn after it (random start actions, exploration noise,
    minibatches) is exactly the runs of ``seeds``' own. The networks are small: the build
    that only advances the generator is cheaper than predicting where it would end.
    """
    if weights_seeds is None or list(weights_seeds) == list(seeds or []):
        return _build_agent(config, env, device, seeds)
    if seeds is None or len(weights_seeds) != len(seeds):
        raise ValueError(
            f"weights_seeds={list(weights_seeds)} needs one weights seed per seed "
            f"(seeds={None if seeds is None else list(seeds)})"
        )
    agent = _build_agent(config, env, device, weights_seeds)
    _build_agent(config, env, device, seeds)  # discarded: it only advances the generator
    return agent


def _build_agent(
    config: AlgorithmConfig, env: EnvBase, device: str, seeds: Sequence[int] | None
) -> PopulationAgent:
    if isinstance(config, AdInfoHRLConfig):
        if seeds is not None and len(seeds) > 1:
            raise ValueError(
                f"seeds={list(seeds)}: algo=adinfohrl trains one seed per process (its option "
                "actor is not stacked over runs); give one seed"
            )
        if seeds is not None:
            torch.manual_seed(seeds[0])
        return PopulationOfOne(make_adinfohrl_agent(config, env, device=device))
    return make_actor_critic_agent(config, env, device=device, seeds=seeds)


def make_agent_env(
    env_config: PegInHoleConfig,
    randomization: RandomizationConfig | None,
    agent: Agent | None,
    *,
    seed: int,
) -> EnvBase:
    """The peg-in-hole env plus whatever per-step state the agent's policy carries."""
    env = make_env(env_config, randomization=randomization, seed=seed)
    for transform in agent.env_transforms() if agent is not None else ():
        env.append_transform(transform)
    return env


def make_population_env(
    env_config: PegInHoleConfig,
    randomization: RandomizationConfig | None,
    agent: PopulationAgent,
    *,
    seeds: Sequence[int] | Sequence[Sequence[int]],
    device: str | torch.device = "cpu",
) -> EnvBase:
    """One env of batch ``np.shape(seeds)`` (``[N]`` to collect, ``[N, E]`` to evaluate):
    member ``i`` is the agent env of seed ``seeds[i]``, with its own domain randomisation
    and episode boundaries (partial resets), plus the transforms the agent's policy needs.
    """
    env = make_batched_env(env_config, randomization=randomization, seeds=seeds, device=device)
    for transform in agent.env_transforms():
        env.append_transform(transform)
    return env


def make_population_eval_env(
    env_config: PegInHoleConfig,
    randomization: RandomizationConfig | None,
    agent: PopulationAgent,
    *,
    seeds: Sequence[int],
    episodes: int,
    device: str | torch.device = "cpu",
) -> EnvBase:
    """The ``[N, episodes]`` env :func:`~aac_rl.train.evaluation.evaluate_batched` steps: row
    ``n`` holds the evaluation episodes of the run of evaluation seed ``seeds[n]`` (it
    re-seeds them before every evaluation). On ``device``, where the policy acts."""
    return make_population_env(
        env_config, randomization, agent, seeds=episode_seeds(seeds, episodes), device=device
    )


def make_logger(
    config: LoggerConfig, run_dir: Path, run_name: str, state: dict | None = None
) -> Logger | None:
    if config.backend == "none":
        return None
    kwargs = {}
    if config.backend == "wandb":
        kwargs["wandb_kwargs"] = {"mode": config.mode, "project": config.project}
    return get_logger(
        config.backend,
        logger_name=str(run_dir / "logs"),
        experiment_name=run_name,
        state_dict=state,
        **kwargs,
    )
