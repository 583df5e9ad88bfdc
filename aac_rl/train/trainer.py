"""The training loop behind ``aac-rl train``: one loop for a population of N ≥ 1 runs.

One readable loop, as in TorchRL's ``sota-implementations``: a ``Collector`` runs the agent's
exploration policy (random actions for the first frames) on one env of batch ``[N]`` (member
``n`` seeded from its own seed), every ``[N, frames]`` batch goes into a ``[T, N]`` replay
buffer from which each run samples only its own transitions, and ``utd_ratio`` updates per
collected frame follow — each one a step of all N runs, whose networks are stacked along a run
dimension (:mod:`aac_rl.agents.batched`); the agent's ``update`` owns the policy delay and its
target/snapshot updater. Every ``eval_every`` frames each run's deterministic policy is
evaluated on that run's own fixed evaluation seeds, all runs' episodes stepped as one
``[N, E]`` env (:func:`~aac_rl.train.evaluation.evaluate_batched`). A single run (``seed=``)
is a population of one; ``seeds=[...]`` trains several seeds as one population.

Each member writes exactly the folder a single run writes (``config.yaml``, ``metrics.jsonl``,
``summary.json``, logger files, a ``checkpoint.pt`` holding that member alone and, once it
has finished, ``networks.pt``, its trained networks), so evaluation, transfer, plots and
suites read a member as a single run. A transfer (``init_from``) starts each member from its
source's trained networks with fresh targets, optimisers and counters
(:mod:`aac_rl.agents.transfer`). The population's own checkpoint
(all runs stacked, the replay buffer, every member's logger state) is what a resume reads:
the member's ``checkpoint.pt`` itself when the population is one run in its own folder,
``population.pt`` in the population folder otherwise.

Training is cut into *segments* of ``checkpoint_every`` frames. Each segment starts a fresh
collector on fresh envs seeded from (seed, segment), and ends with a checkpoint. Because the
episodes in flight end at a segment boundary whether or not the run is interrupted, a run
killed and resumed from its last checkpoint is the same run as one that never stopped.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

import torch
from omegaconf import OmegaConf
from torchrl.collectors import Collector
from torchrl.data import ReplayBuffer
from tqdm import tqdm

from aac_rl.agents import PopulationAgent
from aac_rl.train.builders import (
    make_agent,
    make_agent_env,
    make_logger,
    make_population_env,
    make_population_eval_env,
)
from aac_rl.train.checkpoint import (
    CHECKPOINT_NAME,
    POPULATION_CHECKPOINT_NAME,
    Progress,
    load_checkpoint,
    load_networks,
    restore_replay_buffer,
    restore_rng,
    save_checkpoint,
    save_networks,
)
from aac_rl.train.config import Experiment
from aac_rl.train.evaluation import evaluate_batched
from aac_rl.train.machine import machine_info
from aac_rl.train.memory import check_population_fits
from aac_rl.train.replay import make_population_replay_buffer

METRICS_NAME = "metrics.jsonl"
SUMMARY_NAME = "summary.json"
"""Written when a run has finished: its presence marks the run as done."""
SOURCE_FRAMES_KEY = "source_frames"
"""Frames the ``init_from`` policy had been trained for (in the summary of a transfer run)."""
EVAL_SEED_OFFSET = 1_000_003
"""Evaluation episodes are seeded apart from training ones (seed + this offset)."""
SEGMENT_SEED_STRIDE = 7919
"""Segment ``k`` of the run of seed ``s`` collects on an env seeded ``s + k * stride``."""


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
    """Run (or continue) ``experiment``: one run, or with ``seeds=`` one population.

    Returns the run's summary (final evaluation metrics); for ``seeds=``, ``{"seed<s>":
    summary}`` per member.
    """
    members = experiment.members()
    population_dir = Path(experiment.run.output_dir)
    if experiment.is_population:
        population_dir.mkdir(parents=True, exist_ok=True)
        OmegaConf.save(experiment.to_config(), population_dir / "config.yaml")
    summaries = train_population(members, population_dir, resume=resume)
    if not experiment.is_population:
        return summaries[0]
    return {Path(m.run.output_dir).name: s for m, s in zip(members, summaries)}


def train_population(
    members: Sequence[Experiment],
    population_dir: Path,
    *,
    resume: bool = False,
    checkpoint_name: str | None = None,
) -> list[dict]:
    """Train ``members`` — single-run experiments that differ only in their seed, output
    folder and ``init_from`` source — as one population; returns one summary per member.

    ``population_dir`` keeps the population's checkpoint, ``checkpoint_name`` (default:
    the member's ``checkpoint.pt`` when ``population_dir`` is the only member's own folder,
    else ``population.pt``).
    """
    _check_population(members)
    first = members[0]
    run, algo = first.run, first.algo
    seeds = [member.run.seed for member in members]
    member_dirs = [Path(member.run.output_dir) for member in members]
    population_dir = Path(population_dir)
    own_folder = member_dirs == [population_dir]
    if checkpoint_name is None:
        checkpoint_name = CHECKPOINT_NAME if own_folder else POPULATION_CHECKPOINT_NAME
    if checkpoint_name == CHECKPOINT_NAME and not own_folder:
        raise ValueError(f"{population_dir}: {CHECKPOINT_NAME} names a single run's checkpoint")
    num_members = len(members)
    for member, run_dir in zip(members, member_dirs):
        run_dir.mkdir(parents=True, exist_ok=True)
        OmegaConf.save(member.to_config(), run_dir / "config.yaml")
    torch.manual_seed(seeds[0])

    # Builders: one member env (for specs) -> memory check -> agent -> its envs, the rest.
    spec_env = make_agent_env(first.env, first.randomization, None, seed=seeds[0])
    check_population_fits(spec_env, num_members, run.buffer_size, algo, run.device)
    weights_seeds = [seed + run.weights_seed_offset for seed in seeds]
    agent = make_agent(algo, spec_env, device=run.device, seeds=seeds, weights_seeds=weights_seeds)
    spec_env.close()
    eval_seeds = [seed + EVAL_SEED_OFFSET for seed in seeds]
    eval_env = None  # built at the first evaluation (a resumed, finished run needs none)
    # adInfoHRL may draw more rows per update (a separate option-policy minibatch) and learn
    # before its random phase ends (first_update_frame); for DDPG/TD3/AAC both are the defaults.
    replay_buffer = make_population_replay_buffer(
        run.buffer_size, algo.replay_sample_size, num_members, device=run.device
    )
    random_frames, first_update = algo.init_random_frames, algo.first_update_frame
    sources = [{} for _ in members]
    if run.init_from is not None:
        sources = _load_for_transfer(agent, [member.run.init_from for member in members])
        random_frames, first_update = 0, run.transfer_learning_starts
    learning_starts = max(first_update, algo.batch_size)

    progress = Progress(next_eval=run.eval_every, learning=[{} for _ in members])
    logger_states, last_evals = [None] * num_members, [{} for _ in members]
    if resume and (population_dir / checkpoint_name).exists():
        progress, logger_states, last_evals = _resume(
            population_dir / checkpoint_name, member_dirs, agent, replay_buffer
        )
    loggers = [
        make_logger(first.logger, run_dir, run_dir.name, state)
        for run_dir, state in zip(member_dirs, logger_states)
    ]

    timers = _Timers(progress.seconds)
    bar = tqdm(
        total=run.total_frames, initial=progress.frames, disable=not run.progress, unit="frame"
    )
    while progress.frames < run.total_frames:
        segment_frames = min(run.checkpoint_every, run.total_frames - progress.frames)
        segment_seeds = [seed + SEGMENT_SEED_STRIDE * progress.segments for seed in seeds]
        collector = Collector(  # closes its env once it has collected total_frames
            make_population_env(first.env, first.randomization, agent, seeds=segment_seeds),
            agent.exploration_policy,
            frames_per_batch=run.frames_per_batch * num_members,
            total_frames=segment_frames * num_members,
            init_random_frames=max(0, random_frames - progress.frames) * num_members,
            env_device="cpu",
            policy_device=run.device,
            storing_device=run.device,
            auto_register_policy_transforms=True,  # TorchRL >= 0.16's default
        )
        batches = iter(collector)
        while True:
            with timers("collect"):
                batch = next(batches, None)
            if batch is None:
                break
            batch = batch.reshape(num_members, -1)  # [N, frames]: the run dimension first
            observe_metrics = agent.observe(batch)
            replay_buffer.extend(batch.select(*agent.replay_keys, strict=False))
            frames = batch.shape[-1]
            progress.frames += frames
            bar.update(frames)

            # utd_ratio updates per frame collected since learning started, caught up per batch.
            due = math.floor((progress.frames - learning_starts) * run.utd_ratio) - progress.updates
            for _ in range(max(0, due)):
                with timers("sample"):
                    sample = replay_buffer.sample()
                with timers("update"):
                    update_actor = progress.updates >= run.transfer_critic_warmup
                    update_metrics = agent.update(sample, update_actor=update_actor)
                progress.updates += 1
            learnt = [update_metrics] if due > 0 else []
            learnt += [observe_metrics] if observe_metrics is not None else []
            for metrics in learnt:
                metrics = metrics.cpu()
                for member, (sums, logger) in enumerate(zip(progress.learning, loggers)):
                    for name, value in _scalars(metrics[member]):
                        _accumulate(sums, f"train/{name}", value)
                        if logger is not None:
                            logger.log_scalar(f"train/{name}", value, step=progress.frames)

            if progress.frames >= progress.next_eval and run.eval_episodes > 0:
                with timers("eval"):
                    if eval_env is None:
                        eval_env = make_population_eval_env(
                            first.env, first.randomization, agent, seeds=eval_seeds,
                            episodes=run.eval_episodes, device=run.device,
                        )
                    results = evaluate_batched(
                        eval_env, agent.policy, seeds=eval_seeds, max_steps=first.env.episode_steps
                    )
                for member, result in enumerate(results):
                    last_evals[member] = result.as_metrics()
                    _record(member_dirs[member], loggers[member], progress.frames,
                            {**last_evals[member], **timers.as_metrics()},
                            learning=_pop_means(progress.learning[member]))
                progress.next_eval += run.eval_every
                bar.set_postfix(
                    success=f"{_mean(r.success_rate for r in results):.2f}",
                    ret=f"{_mean(r.mean_return for r in results):.2f}",
                )
        collector.shutdown()
        progress.segments += 1
        with timers("checkpoint"):
            _save(agent, progress, loggers, replay_buffer if run.save_replay_buffer else None,
                  population_dir, checkpoint_name, member_dirs)
    bar.close()
    summaries, machine = [], machine_info(run.device)
    for member, (run_dir, source, last_eval) in enumerate(zip(member_dirs, sources, last_evals)):
        save_networks(run_dir, agent.networks_of(agent.member_state_dict(member)), progress.frames)
        summary = {"frames": progress.frames, "updates": progress.updates, **source, **last_eval}
        summary.update(timers.as_metrics())
        summary["machine"] = machine
        (run_dir / SUMMARY_NAME).write_text(json.dumps(summary, indent=2))
        summaries.append(summary)
    if eval_env is not None:
        eval_env.close()
    return summaries


def _check_population(members: Sequence[Experiment]) -> None:
    """Members may differ only in seed, output folder and ``init_from`` source."""
    if not members:
        raise ValueError("a population needs at least one member")
    first_run = members[0].run

    def shared(member: Experiment) -> tuple[dict, Experiment]:
        # Compared as fields, not as a rebuilt RunConfig: one without init_from would refuse
        # a re-train's transfer_learning_starts.
        run = {name: value for name, value in vars(member.run).items()
               if name not in ("seed", "output_dir", "init_from")}
        return run, dataclasses.replace(member, run=first_run)

    for member in members[1:]:
        if shared(member) != shared(members[0]):
            raise ValueError(
                f"{member.run.output_dir}: a population's members may differ only in seed, "
                "output_dir and init_from"
            )
    seeds = [member.run.seed for member in members]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds={seeds}: a population's members need distinct seeds")
    if len({member.run.output_dir for member in members}) != len(members):
        raise ValueError("a population's members need distinct output_dir folders")
    if (members[0].run.init_from is None) != all(m.run.init_from is None for m in members):
        raise ValueError("init_from: give every member of a population a source, or none")


def _save(
    agent: PopulationAgent,
    progress: Progress,
    loggers: list,
    replay_buffer: ReplayBuffer | None,
    population_dir: Path,
    checkpoint_name: str,
    member_dirs: Sequence[Path],
) -> None:
    """Each member's own checkpoint, then (last: it is what a resume reads) the population's."""
    logger_states = [logger.state_dict() if logger is not None else None for logger in loggers]
    if checkpoint_name != CHECKPOINT_NAME:
        for member, run_dir in enumerate(member_dirs):
            member_progress = dataclasses.replace(
                progress, learning=[progress.learning[member]]
            )
            save_checkpoint(
                run_dir,
                agent_state=agent.member_state_dict(member),
                progress=member_progress,
                logger_states=[logger_states[member]],
                replay_buffer=None,
            )
    save_checkpoint(
        population_dir,
        agent_state=agent.state_dict(),
        progress=progress,
        logger_states=logger_states,
        replay_buffer=replay_buffer,
        name=checkpoint_name,
    )


def _load_for_transfer(agent: PopulationAgent, sources: Sequence[str]) -> list[dict[str, int]]:
    """Start each member from its source run's trained networks (a fine-tuning start:
    :mod:`aac_rl.agents.transfer`); returns what each summary records of its source."""
    loaded = [load_networks(source, agent.networks_of) for source in sources]
    try:
        agent.load_member_networks([networks for networks, _, _ in loaded])
    except (RuntimeError, KeyError, ValueError) as error:
        raise ValueError(
            f"init_from={', '.join(sources)}: the source agent(s) do not fit this run's algo "
            f"config (use the algorithm and network sizes they were trained with): {error}"
        ) from error
    return [{SOURCE_FRAMES_KEY: frames} for _, frames, _ in loaded]


def _resume(
    checkpoint: Path,
    member_dirs: Sequence[Path],
    agent: PopulationAgent,
    replay_buffer: ReplayBuffer,
) -> tuple[Progress, list[dict | None], list[dict[str, float]]]:
    """Restore a population from its checkpoint: agent, buffer, counters, each member's
    metrics file and logger state, RNG states."""
    state = load_checkpoint(checkpoint)
    agent.load_state_dict(state["agent"])
    if not restore_replay_buffer(checkpoint.parent, state, replay_buffer):
        print(f"warning: {checkpoint} has no saved replay buffer; resuming with an empty one")
    progress = Progress(**state["progress"])
    last_evals = []
    for run_dir in member_dirs:
        evaluations = _truncate_metrics(run_dir / METRICS_NAME, progress.frames)
        last = evaluations[-1] if evaluations else {}
        last_evals.append({k: v for k, v in last.items() if k.startswith("eval/")})
    restore_rng(state)  # last: building the agent and the envs drew from the RNGs
    return progress, state["loggers"], last_evals


def _mean(values: Iterator[float]) -> float:
    values = list(values)
    return sum(values) / len(values)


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
