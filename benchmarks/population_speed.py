"""Population speed: run-updates/s and end-to-end frames/s of N runs trained as one population,
against N separate single runs and Stable-Baselines3 TD3.

*Updates.* For each network size and N, one TD3 update of a population (``agent.update`` on a
``[N, B]`` sample: a critic step, and every second call an actor step plus the Polyak update)
is timed, and reported as run-updates/s (N updates per call). "Separate" is N single runs
(populations of one, i.e. today's ``aac-rl train``) doing their updates one after another on
the same core, so its run-updates/s is that of N = 1 whatever N. The plain-PyTorch TD3 update
of ``update_speed.py`` (same networks, no TensorDict) is the floor of a single run's update.
Also timed: the critic's forward + backward for N runs, stacked as batched linear layers
(``baddbmm``, what the agents use) and as stacked ``nn.Linear`` parameters under
``torch.vmap`` (the ``MultiAgentMLP(share_params=False)`` approach).

*End to end.* ``aac-rl train`` with ``seeds=[0..N-1]`` (no evaluation, no checkpoint in
between), aggregate frames/s = N x frames / seconds, against N = 1 (separate runs: the same
frames/s whatever N, on one core) and SB3's TD3 on the Gymnasium registration of the same env.

Times are CPU seconds of this process (``time.process_time``; one torch thread), the minimum
over interleaved rounds for the updates: on a shared machine wall time mostly measures the
other processes.

    python benchmarks/population_speed.py                                   # updates only
    python benchmarks/population_speed.py --end-to-end --frames 600         # plus training
    python benchmarks/population_speed.py --hidden 400-300 --sizes 1 10 50 200 --device cuda
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import torch
from tensordict import TensorDict
from torch import nn
from torch.func import functional_call, stack_module_state

sys.path.insert(0, str(Path(__file__).parent))
from update_speed import plain_td3_update_fn  # noqa: E402

from aac_rl.agents import ActorCriticConfig, make_actor_critic_agent, make_networks  # noqa: E402
from aac_rl.agents.batched import stack_mlps  # noqa: E402
from aac_rl.envs import make_env  # noqa: E402
from aac_rl.train.config import Experiment, load_config  # noqa: E402
from aac_rl.train.trainer import train  # noqa: E402

OBS_DIM, ACTION_DIM = 12, 6


def sample(runs: int, batch: int, device: str) -> TensorDict:
    shape = (runs, batch) if runs else (batch,)
    flags = torch.zeros(*shape, 1, dtype=torch.bool)
    return TensorDict({
        "observation": torch.randn(*shape, OBS_DIM),
        "action": torch.rand(*shape, ACTION_DIM) * 2 - 1,
        ("next", "observation"): torch.randn(*shape, OBS_DIM),
        ("next", "reward"): torch.randn(*shape, 1),
        ("next", "done"): flags,
        ("next", "terminated"): flags.clone(),
    }, list(shape)).to(device)


def sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def clock(device: str) -> float:
    """CPU seconds of this process; wall seconds on an accelerator (its kernels run apart)."""
    return time.perf_counter() if device.startswith("cuda") else time.process_time()


def time_calls(calls: dict, repeats: int, rounds: int, device: str) -> dict[str, float]:
    """Minimum over interleaved rounds of the mean seconds per call."""
    for call in calls.values():
        for _ in range(3):
            call()
    best = {name: float("inf") for name in calls}
    for _ in range(rounds):
        for name, call in calls.items():
            sync(device)
            start = clock(device)
            for _ in range(repeats):
                call()
            sync(device)
            best[name] = min(best[name], (clock(device) - start) / repeats)
    return best


def update_speed(hidden: tuple[int, ...], sizes: list[int], args) -> list[dict]:
    env = make_env()
    config = ActorCriticConfig(algo="td3", hidden_sizes=hidden, batch_size=args.batch_size)
    rows = []
    single = make_actor_critic_agent(config, env, device=args.device, seeds=[0])
    one = sample(1, args.batch_size, args.device)
    actor, critics = make_networks(config, env)
    plain = plain_td3_update_fn(actor, critics, env.action_spec_unbatched, policy_delay=2)
    plain_batch = sample(0, args.batch_size, "cpu")
    calls = {"single": lambda: single.update(one)}
    if args.device == "cpu":
        calls["plain"] = lambda: plain(plain_batch)
    base = time_calls(calls, args.repeats, args.rounds, args.device)
    for runs in sizes:
        agent = make_actor_critic_agent(config, env, device=args.device, seeds=range(runs))
        batch = sample(runs, args.batch_size, args.device)
        critic_calls = critic_forward_backward(hidden, runs, args.batch_size, args.device)
        timed = time_calls({"population": lambda: agent.update(batch), **critic_calls},
                           args.repeats, args.rounds, args.device)
        rows.append({
            "hidden": "-".join(map(str, hidden)), "N": runs,
            "population run-updates/s": runs / timed["population"],
            "separate run-updates/s": 1 / base["single"],
            "speed-up": base["single"] * runs / timed["population"],
            "N=1 / plain": base["single"] / base["plain"] if "plain" in base else float("nan"),
            "critic bmm ms": 1e3 * timed["bmm"], "critic vmap ms": 1e3 * timed["vmap"],
        })
        print(rows[-1], flush=True)
    return rows


def critic_forward_backward(hidden, runs: int, batch: int, device: str) -> dict:
    """One critic's forward + backward for ``runs`` runs: batched matmul vs vmap."""
    def mlp():
        return nn.Sequential(*[m for a, b in zip((OBS_DIM + ACTION_DIM, *hidden), (*hidden, 1))
                               for m in (nn.Linear(a, b), nn.ReLU())][:-1])
    members = [mlp().to(device) for _ in range(runs)]
    batched = stack_mlps(members).to(device)
    params, buffers = stack_module_state(members)
    template = mlp().to("meta")
    x = torch.randn(runs, batch, OBS_DIM + ACTION_DIM, device=device)

    def by_vmap():
        out = torch.vmap(lambda p, b, xi: functional_call(template, (p, b), (xi,)))(
            params, buffers, x)
        out.sum().backward()

    def by_bmm():
        batched(x).sum().backward()

    return {"bmm": by_bmm, "vmap": by_vmap}


def end_to_end(hidden: tuple[int, ...], sizes: list[int], args) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        def frames_per_second(runs: int) -> float:
            cfg = load_config("train", [
                "algo=td3", f"algo.hidden_sizes=[{','.join(map(str, hidden))}]",
                f"algo.batch_size={args.batch_size}", f"algo.init_random_frames={args.frames // 3}",
                f"total_frames={args.frames}", f"checkpoint_every={args.frames}",
                "save_replay_buffer=false", "eval_episodes=0", "logger=none", "progress=false",
                f"buffer_size={args.frames}", f"device={args.device}",
                f"seeds=[{','.join(map(str, range(runs)))}]", f"output_dir={folder}/n{runs}",
            ])
            start = clock(args.device)
            train(Experiment.from_config(cfg))
            return runs * args.frames / (clock(args.device) - start)

        single = frames_per_second(1)
        sb3 = sb3_frames_per_second(hidden, args) if args.sb3 else float("nan")
        for runs in sizes:
            population = single if runs == 1 else frames_per_second(runs)
            rows.append({"hidden": "-".join(map(str, hidden)), "N": runs,
                         "population frames/s": population, "separate frames/s": single,
                         "speed-up": population / single, "SB3 TD3 frames/s": sb3,
                         "vs SB3": population / sb3})
            print(rows[-1], flush=True)
    return rows


def sb3_frames_per_second(hidden, args) -> float:
    import gymnasium as gym
    import numpy as np
    from stable_baselines3 import TD3
    from stable_baselines3.common.noise import NormalActionNoise

    import aac_rl.envs  # noqa: F401  (registers aac_rl/PegInHole-v0)

    model = TD3("MlpPolicy", gym.make("aac_rl/PegInHole-v0"), learning_rate=1e-3,
                buffer_size=args.frames, learning_starts=args.frames // 3,
                batch_size=args.batch_size, train_freq=(10, "step"), gradient_steps=10,
                policy_delay=2, target_policy_noise=0.2, target_noise_clip=0.2,
                action_noise=NormalActionNoise(np.zeros(6), 0.1 * np.ones(6)),
                policy_kwargs={"net_arch": list(hidden)}, device="cpu", seed=0)
    start = time.process_time()
    model.learn(total_timesteps=args.frames)
    return args.frames / (time.process_time() - start)


def table(rows: list[dict]) -> str:
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        lines.append("| " + " | ".join(f"{v:.3g}" if isinstance(v, float) else str(v)
                                       for v in row.values()) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hidden", nargs="+", default=["64-64", "256-256", "400-300"])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 2, 5, 10, 20])
    parser.add_argument("--batch-size", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--end-to-end", action="store_true")
    parser.add_argument("--e2e-sizes", type=int, nargs="+", default=[1, 5, 10])
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--no-sb3", dest="sb3", action="store_false")
    args = parser.parse_args()
    torch.set_num_threads(1)
    sizes = [tuple(int(w) for w in h.split("-")) for h in args.hidden]
    updates = [row for hidden in sizes for row in update_speed(hidden, args.sizes, args)]
    print("\nUpdates (" + args.device + ")\n" + table(updates))
    if args.end_to_end:
        e2e = [row for hidden in sizes for row in end_to_end(hidden, args.e2e_sizes, args)]
        print("\nEnd to end (" + args.device + ")\n" + table(e2e))


if __name__ == "__main__":
    main()
