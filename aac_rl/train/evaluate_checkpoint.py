"""``aac-rl evaluate``: a trained policy on any env configuration (the paper's "tested").

The agent is rebuilt from the algorithm config saved with the run, its trained networks loaded
(from the run's ``networks.pt``, or from a checkpoint: a file, or the folder of a run still
training), and its deterministic policy evaluated with the same protocol as during training
(``evaluate_batched``: ``episodes`` episodes seeded from ``seed``, stepped as one batched env).
The observation is the same 12-D state whatever the number of pegs, so a single-peg policy can
be tested on the dual or triple task. ``per_episode=true`` adds each episode's
:class:`~aac_rl.train.evaluation.EpisodeRecord` (outcome, end pose, action saturation, option
use, the critic's estimate beside the discounted return): with ``seed`` set to the run's
seed + ``EVAL_SEED_OFFSET`` and ``episodes`` to its ``eval_episodes``, these are the episodes
of the run's own evaluations, so a collapse in its curve can be looked at episode by episode.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import imageio.v2 as imageio
import torch
from omegaconf import DictConfig, OmegaConf
from torchrl.envs.utils import ExplorationType, set_exploration_type

from aac_rl.envs import PegInHoleConfig, RandomizationConfig
from aac_rl.train.builders import make_agent, make_agent_env, make_population_eval_env
from aac_rl.train.checkpoint import load_networks, networks_path
from aac_rl.train.config import Experiment
from aac_rl.train.evaluation import EpisodeRecord, EvalResult, episode_seeds, rollout_batched
from aac_rl.train.trainer import SOURCE_FRAMES_KEY


def evaluate_checkpoint(cfg: DictConfig, *, use_run_env: bool) -> dict:
    run_dir = networks_path(cfg.checkpoint).parent
    trained = Experiment.from_config(OmegaConf.load(run_dir / "config.yaml"))
    if use_run_env:
        env_config, randomization = trained.env, trained.randomization
    else:
        env = OmegaConf.to_container(cfg.env, resolve=True)
        ranges = {k: v for k, v in env.pop("randomization").items() if v is not None}
        env_config = PegInHoleConfig.from_dict(env)
        randomization = RandomizationConfig.from_dict(ranges) if ranges else None

    spec_env = make_agent_env(env_config, randomization, None, seed=cfg.seed)
    agent = make_agent(trained.algo, spec_env)
    spec_env.close()
    networks, frames, source = load_networks(cfg.checkpoint, agent.networks_of)
    agent.load_networks(networks)
    # The agent is a population of one: evaluated as the trainer evaluates it.
    episodes = make_population_eval_env(
        env_config, randomization, agent, seeds=[cfg.seed], episodes=cfg.episodes
    )
    (rollouts,) = rollout_batched(
        episodes, agent.policy, seeds=[cfg.seed], max_steps=env_config.episode_steps
    )
    action_bound = episodes.action_spec_unbatched.high
    episodes.close()
    result = EvalResult.from_episodes(rollouts)
    setting = f"{env_config.n_pegs}peg_f{env_config.friction}_c{env_config.clearance_mm}"
    metrics = {
        "checkpoint": str(source),
        SOURCE_FRAMES_KEY: frames,
        "n_pegs": env_config.n_pegs,
        "friction": env_config.friction,
        "clearance_mm": env_config.clearance_mm,
        **result.as_metrics(),
    }
    if cfg.per_episode:
        first_steps = torch.stack([rollout[0] for rollout in rollouts]).unsqueeze(0)  # [1, E]
        estimates = agent.critic_estimate(first_steps)[0].tolist()
        metrics["episodes"] = [
            asdict(EpisodeRecord.from_episode(
                rollout, seed=int(seed), observation_scale=trained.algo.observation_scale,
                action_bound=action_bound, gamma=trained.algo.gamma, critic_estimate=estimate,
            ))
            for rollout, seed, estimate in zip(
                rollouts, episode_seeds(cfg.seed, cfg.episodes), estimates
            )
        ]
    output = Path(cfg.output) if cfg.output else run_dir / f"evaluate_{setting}.json"
    output.write_text(json.dumps(metrics, indent=2))
    if cfg.video:
        env = make_agent_env(env_config, randomization, agent, seed=cfg.seed)
        metrics["video"] = str(record_video(
            env, agent.member_policy(0), output.with_suffix(".mp4"), env_config.episode_steps
        ))
        env.close()
    return metrics


@torch.no_grad()
def record_video(env, policy, path: Path, max_steps: int, fps: int = 25) -> Path:
    """One deterministic episode, rendered with the env's EGL renderer, as an mp4."""
    frames = []
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        td = env.reset()
        for _ in range(max_steps):
            frames.append(env.render())
            td = env.step(policy(td))
            if td["next", "done"].any():
                break
            td = td["next"]
    imageio.mimsave(path, frames, fps=fps)
    return path
