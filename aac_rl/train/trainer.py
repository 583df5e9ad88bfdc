"""The training loop behind ``aac-rl train``.

One readable loop, as in TorchRL's ``sota-implementations``: a ``Collector`` runs the agent's
exploration policy (random actions for the first frames), every batch goes into a uniform replay
buffer, and ``utd_ratio`` updates per collected frame follow; the agent's ``update`` owns the
policy delay and its target/snapshot updater. The deterministic policy is evaluated every
``eval_every`` frames.

Training is cut into *segments* of ``checkpoint_every`` frames. Each segment starts a fresh
collector on a fresh env seeded from (seed, segment), and ends with a checkpoint. Because the
episode in flight ends at a segment boundary whether or not the run is interrupted, a run killed
and resumed from its last checkpoint is the same run as one that never stopped.
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from collections.abc import Iterator
from pathlib import Path

import torch
from omegaconf import OmegaConf
from torchrl.collectors import Collector
from torchrl.data import ReplayBuffer
from tqdm import tqdm

from aac_rl.agents import Agent
from aac_rl.train.builders import make_agent, make_agent_env, make_logger, make_replay_buffer
from aac_rl.train.checkpoint import (
    CHECKPOINT_NAME,
    Progress,
    load_checkpoint,
    restore_replay_buffer,
    restore_rng,
    save_checkpoint,
)
from aac_rl.train.config import Experiment
from aac_rl.train.evaluation import evaluate

METRICS_NAME = "metrics.jsonl"
SUMMARY_NAME = "summary.json"
"""Written when a run has finished: its presence marks the run as done."""
SOURCE_FRAMES_KEY = "source_frames"
"""Frames the ``init_from`` policy had been trained for (in the summary of a transfer run)."""
EVAL_SEED_OFFSET = 1_000_003
"""Evaluation episodes are seeded apart from training ones (seed + this offset)."""


class _Timers:
    """Seconds spent per phase, for the metrics and the final summary; adds to ``total``."""

    def __init__(self, total: dict[str, float]) -> None:
        self.total = total

    @contextlib.contextmanager
    def __call__(self, phase: str) -> Iterator[None]:
        start = time.perf_counter()
        yield
        self.total[phase] = self.total.get(phase, 0.0) + time.perf_counter() - start

    def as_metrics(self) -> dict[str, float]:
        return {f"time/{phase}_s": seconds for phase, seconds in self.total.items()}


def train(experiment: Experiment, *, resume: bool = False) -> dict:
    """Run (or continue) one training run; returns the final evaluation metrics."""
    run, algo = experiment.run, experiment.algo
    run_dir = Path(run.output_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(experiment.to_config(), run_dir / "config.yaml")
    torch.manual_seed(run.seed)

    # Builders: env (for specs) -> agent -> the envs the agent's policy runs in, and the rest.
    spec_env = make_agent_env(experiment.env, experiment.randomization, None, seed=run.seed)
    agent = make_agent(algo, spec_env, device=run.device)
    spec_env.close()
    eval_env = make_agent_env(experiment.env, experiment.randomization, agent, seed=run.seed)
    # adInfoHRL's config may ask for more rows per update (a separate option-policy minibatch)
    # and for learning before its policy acts (learning_starts); other algorithms do neither.
    replay_buffer = make_replay_buffer(
        run.buffer_size, getattr(algo, "replay_sample_size", algo.batch_size)
    )
    random_frames, source = algo.init_random_frames, {}
    first_update = getattr(algo, "first_update_frame", random_frames)
    if run.init_from is not None:
        source = _load_for_transfer(agent, run.init_from)
        random_frames = first_update = 0
    learning_starts = max(first_update, algo.batch_size)

    progress, logger_state, last_eval = Progress(next_eval=run.eval_every), None, {}
    if resume and (run_dir / CHECKPOINT_NAME).exists():
        progress, logger_state, last_eval = _resume(run_dir, agent, replay_buffer)
    logger = make_logger(experiment.logger, run_dir, run_dir.name, logger_state)

    timers = _Timers(progress.seconds)
    bar = tqdm(
        total=run.total_frames, initial=progress.frames, disable=not run.progress, unit="frame"
    )
    while progress.frames < run.total_frames:
        segment_frames = min(run.checkpoint_every, run.total_frames - progress.frames)
        segment_seed = run.seed + 7919 * progress.segments
        collector = Collector(  # closes its env once it has collected total_frames
            make_agent_env(experiment.env, experiment.randomization, agent, seed=segment_seed),
            agent.exploration_policy,
            frames_per_batch=run.frames_per_batch,
            total_frames=segment_frames,
            init_random_frames=max(0, random_frames - progress.frames),
            auto_register_policy_transforms=True,  # TorchRL >= 0.16's default
        )
        batches = iter(collector)
        while True:
            with timers("collect"):
                batch = next(batches, None)
            if batch is None:
                break
            batch = batch.reshape(-1)
            observe_metrics = agent.observe(batch)
            replay_buffer.extend(batch.select(*agent.replay_keys, strict=False))
            progress.frames += batch.numel()
            bar.update(batch.numel())

            # utd_ratio updates per frame collected since learning started, caught up per batch.
            due = math.floor((progress.frames - learning_starts) * run.utd_ratio) - progress.updates
            for _ in range(max(0, due)):
                with timers("sample"):
                    sample = replay_buffer.sample()
                with timers("update"):
                    update_metrics = agent.update(sample)
                progress.updates += 1
            learnt = [update_metrics] if due > 0 else []
            learnt += [observe_metrics] if observe_metrics is not None else []
            for metrics in learnt:
                for name, value in _scalars(metrics):
                    _accumulate(progress.learning, f"train/{name}", value)
                    if logger is not None:
                        logger.log_scalar(f"train/{name}", value, step=progress.frames)

            if progress.frames >= progress.next_eval and run.eval_episodes > 0:
                with timers("eval"):
                    result = evaluate(
                        eval_env,
                        agent.policy,
                        episodes=run.eval_episodes,
                        seed=run.seed + EVAL_SEED_OFFSET,
                        max_steps=experiment.env.episode_steps,
                    )
                last_eval = result.as_metrics()
                _record(run_dir, logger, progress.frames, {**last_eval, **timers.as_metrics()},
                        learning=_pop_means(progress.learning))
                progress.next_eval += run.eval_every
                bar.set_postfix(
                    success=f"{result.success_rate:.2f}", ret=f"{result.mean_return:.2f}"
                )
        collector.shutdown()
        progress.segments += 1
        with timers("checkpoint"):
            save_checkpoint(
                run_dir,
                agent_state=agent.state_dict(),
                progress=progress,
                logger_state=logger.state_dict() if logger is not None else None,
                replay_buffer=replay_buffer if run.save_replay_buffer else None,
            )
    bar.close()
    summary = {"frames": progress.frames, "updates": progress.updates, **source, **last_eval}
    summary.update(timers.as_metrics())
    (run_dir / SUMMARY_NAME).write_text(json.dumps(summary, indent=2))
    eval_env.close()
    return summary


def _load_for_transfer(agent: Agent, init_from: str) -> dict[str, int]:
    """Load the source run's agent; returns what the summary records of the source."""
    state = load_checkpoint(init_from)
    try:
        agent.load_state_dict(state["agent"])
    except (RuntimeError, KeyError) as error:
        raise ValueError(
            f"init_from={init_from}: its agent does not fit this run's algo config "
            f"(use the algorithm and network sizes it was trained with): {error}"
        ) from error
    return {SOURCE_FRAMES_KEY: state["progress"]["frames"]}


def _resume(
    run_dir: Path, agent: Agent, replay_buffer: ReplayBuffer
) -> tuple[Progress, dict | None, dict[str, float]]:
    """Restore a run from its checkpoint: agent, buffer, counters, metrics file, RNG states."""
    state = load_checkpoint(run_dir)
    agent.load_state_dict(state["agent"])
    if not restore_replay_buffer(run_dir, state, replay_buffer):
        print(f"warning: {run_dir} has no saved replay buffer; resuming with an empty one")
    progress = Progress(**state["progress"])
    evaluations = _truncate_metrics(run_dir / METRICS_NAME, progress.frames)
    last = evaluations[-1] if evaluations else {}
    last_eval = {name: value for name, value in last.items() if name.startswith("eval/")}
    restore_rng(state)  # last: building the agent and the envs drew from the RNGs
    return progress, state["logger"], last_eval


def _scalars(metrics) -> Iterator[tuple[str, float]]:
    """A learner's metrics as scalars; a vector (e.g. the option marginal) one per entry."""
    for name, value in metrics.items():
        if value.numel() == 1:
            yield name, float(value)
        else:
            yield from ((f"{name}/{i}", float(v)) for i, v in enumerate(value.flatten()))


def _accumulate(sums: dict[str, list[float]], name: str, value: float) -> None:
    total = sums.setdefault(name, [0.0, 0])
    total[0] += value
    total[1] += 1


def _pop_means(sums: dict[str, list[float]]) -> dict[str, float]:
    """The mean of each accumulated metric; empties the accumulator."""
    means = {name: total / count for name, (total, count) in sums.items()}
    sums.clear()
    return means


def _record(run_dir: Path, logger, frames: int, metrics: dict[str, float],
            learning: dict[str, float] | None = None) -> None:
    """One row of ``metrics.jsonl``: ``metrics`` (also logged) and the ``learning`` means of the
    ``train/*`` scalars since the last row (the logger has already had each value), so that
    ``aac-rl plot`` can draw, e.g., the critic's estimates beside the success rate."""
    with open(run_dir / METRICS_NAME, "a") as file:
        file.write(json.dumps({"frames": frames, **metrics, **(learning or {})}) + "\n")
    if logger is not None:
        for name, value in metrics.items():
            logger.log_scalar(name, value, step=frames)


def _truncate_metrics(path: Path, frames: int) -> list[dict]:
    """Drop the evaluations a killed run logged after its last checkpoint (they are redone);
    returns the ones kept."""
    if not path.exists():
        return []
    kept = [record for line in path.read_text().splitlines()
            if (record := json.loads(line))["frames"] <= frames]
    path.write_text("".join(json.dumps(record) + "\n" for record in kept))
    return kept

