"""Control steps/s of N peg-in-hole envs (summed over members) and the cost of evaluating N runs.

Stepping, random actions (the same pre-drawn ones for every variant), one process, one torch
thread, for each N:

  batched     ``make_batched_env(seeds=range(N))``: one TorchRL env of batch [N]
  SerialEnv   TorchRL's ``SerialEnv`` over N ``make_env`` envs
  one by one  N ``make_env`` envs, each stepped in turn
  composer    N raw ``make_composer_env`` envs in a loop: the floor for any TorchRL wrapper
  composer 2T the same loop split over 2 Python threads (MuJoCo releases the GIL in mj_step,
              composer's Python does not): what stepping members in threads could gain

All variants step with ``step_and_maybe_reset`` (composer: ``reset()`` after a last step), as a
collector does; the variants of one N run interleaved, best of ``--repeats``, because the
machine is shared.

Evaluation, N runs x E deterministic episodes of a 64-64 MLP actor (random weights, so the
episodes run to the time limit, the worst case): ``evaluate_batched`` on one [N, E] env
against ``evaluate`` run by run. Seconds per evaluation round, env construction excluded (and
shown apart, with the resident memory each member of the batched env adds).

    OMP_NUM_THREADS=1 python benchmarks/batched_env_speed.py \
        [--members 1 2 5 10 20] [--steps 100] [--repeats 5] [--eval-members 1 5 10] \
        [--eval-episodes 10]
"""

from __future__ import annotations

import argparse
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import numpy as np
import torch
from tensordict.nn import TensorDictModule
from torchrl.envs import SerialEnv
from torchrl.modules import MLP

from aac_rl.envs import PegInHoleConfig, make_batched_env, make_composer_env, make_env
from aac_rl.train.evaluation import episode_seeds, evaluate, evaluate_batched

THREADS = 2


def _rss_mb() -> float:
    """Resident memory of this process (Linux)."""
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def _steps_per_s(run: Callable[[], None], member_steps: int) -> float:
    start = time.perf_counter()
    run()
    return member_steps / (time.perf_counter() - start)


def bench_torchrl_env(env, actions: torch.Tensor) -> float:
    """``actions`` [T, *env.batch_size, 6] through ``step_and_maybe_reset``."""
    td = env.reset()

    def run():
        nonlocal td
        for action in actions:
            _, td = env.step_and_maybe_reset(td.set("action", action))

    return _steps_per_s(run, actions[..., 0].numel())


def bench_one_by_one(envs, actions: torch.Tensor) -> float:
    tds = [env.reset() for env in envs]

    def run():
        for step in actions:
            for i, env in enumerate(envs):
                _, tds[i] = env.step_and_maybe_reset(tds[i].set("action", step[i]))

    return _steps_per_s(run, actions[..., 0].numel())


def _step_composer(env, action: np.ndarray) -> None:
    if env.step(action).last():
        env.reset()


def bench_composer(envs, actions: np.ndarray, pool: ThreadPoolExecutor | None) -> float:
    for env in envs:
        env.reset()
    if pool is None:
        def run():
            for step in actions:
                for env, action in zip(envs, step):
                    _step_composer(env, action)
    else:
        workers = THREADS
        groups = [range(w, len(envs), workers) for w in range(workers)]
        barrier = threading.Barrier(workers)

        def work(group):  # each thread steps its members, in lockstep with the others
            for step in actions:
                for i in group:
                    _step_composer(envs[i], step[i])
                barrier.wait()

        def run():
            list(pool.map(work, groups))

    return _steps_per_s(run, actions[..., 0].size)


def member_cost(config: PegInHoleConfig, members: int = 20) -> None:
    """Memory and build time per member of a batched env (first thing measured: later builds
    reuse freed memory)."""
    rss, start = _rss_mb(), time.perf_counter()
    env = make_batched_env(config, seeds=list(range(members)))
    env.reset()  # composer compiles each member's physics at its first reset
    seconds = time.perf_counter() - start
    print(f"per member (N = {members}): {(_rss_mb() - rss) / members:.1f} MB resident, "
          f"{seconds / members * 1e3:.0f} ms to build and first reset")
    env.close()


def stepping_table(config: PegInHoleConfig, members: list[int], steps: int,
                   repeats: int) -> None:
    names = ["batched", "SerialEnv", "one by one", "composer", "composer 2T"]
    print(f"\nStepping: control steps/s summed over members, random actions, {steps} steps "
          f"per member, best of {repeats}")
    print(f"{'N':>3} " + " ".join(f"{name:>11}" for name in names)
          + f" {'batched/one-by-one':>19} {'batched/composer':>17}")
    pool = ThreadPoolExecutor(THREADS)
    for n in members:
        generator = torch.Generator().manual_seed(n)
        actions = torch.rand(steps, n, 6, generator=generator) * 2 - 1
        batched = make_batched_env(config, seeds=list(range(n)))
        serial = SerialEnv(n, [partial(make_env, config, seed=i) for i in range(n)])
        singles = [make_env(config, seed=i) for i in range(n)]
        composers = [make_composer_env(config, seed=i) for i in range(n)]
        best = dict.fromkeys(names, 0.0)
        for _ in range(repeats):
            rates = {
                "batched": bench_torchrl_env(batched, actions),
                "SerialEnv": bench_torchrl_env(serial, actions),
                "one by one": bench_one_by_one(singles, actions),
                "composer": bench_composer(composers, actions.numpy(), None),
                "composer 2T": bench_composer(composers, actions.numpy(), pool),
            }
            best = {name: max(best[name], rate) for name, rate in rates.items()}
        serial.close()
        print(f"{n:>3} " + " ".join(f"{best[name]:>11.0f}" for name in names)
              + f" {best['batched'] / best['one by one']:>19.2f}"
              + f" {best['batched'] / best['composer']:>17.2f}")
    pool.shutdown()


def evaluation_table(config: PegInHoleConfig, members: list[int], episodes: int) -> None:
    torch.manual_seed(0)
    actor = TensorDictModule(
        torch.nn.Sequential(MLP(in_features=12, out_features=6, num_cells=[64, 64]),
                            torch.nn.Tanh()),
        in_keys=["observation"], out_keys=["action"])
    steps = config.episode_steps
    print(f"\nEvaluation: seconds per round of N runs x {episodes} episodes of {steps} steps "
          f"(64-64 MLP actor), one round each, env construction apart")
    print(f"{'N':>3} {'one by one':>11} {'batched':>8} {'speed-up':>9} {'build batched':>14}")
    for n in members:
        seeds = list(range(n))
        start = time.perf_counter()
        env = make_batched_env(config, seeds=episode_seeds(seeds, episodes))
        env.reset()  # composer compiles each member's physics at its first reset
        build = time.perf_counter() - start
        start = time.perf_counter()
        evaluate_batched(env, actor, seeds=seeds, max_steps=steps)
        batched = time.perf_counter() - start
        singles = [make_env(config, seed=seed) for seed in seeds]
        for single in singles:
            single.reset()  # compile outside the timing, as for the batched env
        start = time.perf_counter()
        for single, seed in zip(singles, seeds):
            evaluate(single, actor, episodes=episodes, seed=seed, max_steps=steps)
        one_by_one = time.perf_counter() - start
        print(f"{n:>3} {one_by_one:>11.2f} {batched:>8.2f} {one_by_one / batched:>9.2f} "
              f"{build:>14.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--members", type=int, nargs="+", default=[1, 2, 5, 10, 20])
    parser.add_argument("--steps", type=int, default=100, help="control steps per member")
    parser.add_argument("--repeats", type=int, default=5, help="best of N timings")
    parser.add_argument("--eval-members", type=int, nargs="*", default=[1, 5, 10])
    parser.add_argument("--eval-episodes", type=int, default=10)
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = PegInHoleConfig()
    print(f"load average at the start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    member_cost(config)
    stepping_table(config, args.members, args.steps, args.repeats)
    if args.eval_members:
        evaluation_table(config, args.eval_members, args.eval_episodes)
    print(f"\nload average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
