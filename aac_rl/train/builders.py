"""Small builders that turn an :class:`Experiment` into TorchRL objects (env, agent, buffer,
logger), in the spirit of TorchRL's ``sota-implementations/*/utils.py``."""

from __future__ import annotations

from pathlib import Path

from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.envs import EnvBase
from torchrl.record.loggers import Logger, get_logger

from aac_rl.agents import Agent, make_actor_critic_agent
from aac_rl.envs import PegInHoleConfig, RandomizationConfig, make_env
from aac_rl.hrl import AdInfoHRLConfig, make_adinfohrl_agent
from aac_rl.train.config import AlgorithmConfig, LoggerConfig


def make_agent(config: AlgorithmConfig, env: EnvBase, device: str = "cpu") -> Agent:
    if isinstance(config, AdInfoHRLConfig):
        return make_adinfohrl_agent(config, env, device=device)
    return make_actor_critic_agent(config, env, device=device)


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


def make_replay_buffer(size: int, batch_size: int) -> ReplayBuffer:
    return ReplayBuffer(storage=LazyTensorStorage(size), batch_size=batch_size)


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
