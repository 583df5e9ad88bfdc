"""End-to-end training speed: aac_rl's trainer (TD3, AAC) vs Stable-Baselines3's TD3.

All three train on the single-peg task (SB3 through the Gymnasium registration
``aac_rl/PegInHole-v0``, i.e. the same composer task) with the same networks, batch size,
random start frames and update schedule: ``frames_per_batch`` frames collected, then as many
gradient steps (update-to-data ratio 1), policy delay 2. Evaluation is off; the figure is frames
per second over the whole run, random frames included. Run in one process, one after the other:

    python benchmarks/train_speed.py                # 5000 frames each
    python benchmarks/train_speed.py --frames 100000 --only aac   # wall time of one paper run

Stable-Baselines3 is a benchmark extra (``pip install -c constraints.txt -e ".[bench]"``).
"""

from __future__ import annotations

import argparse
import tempfile
import time

import torch

from aac_rl.train.config import Experiment, load_config
from aac_rl.train.trainer import train


def ours(algo: str, args: argparse.Namespace, run_dir: str) -> float:
    cfg = load_config(
        "train",
        [
            f"algo={algo}",
            f"algo.hidden_sizes=[{','.join(map(str, args.hidden))}]",
            f"algo.batch_size={args.batch_size}",
            f"algo.init_random_frames={args.random_frames}",
            f"total_frames={args.frames}",
            f"frames_per_batch={args.frames_per_batch}",
            f"checkpoint_every={args.frames}",
            "save_replay_buffer=false",
            "eval_episodes=0",
            "logger=none",
            "progress=false",
            f"output_dir={run_dir}/{algo}",
        ],
    )
    start = time.perf_counter()
    train(Experiment.from_config(cfg))
    return args.frames / (time.perf_counter() - start)


def stable_baselines3_td3(args: argparse.Namespace) -> float:
    import gymnasium as gym
    import numpy as np
    from stable_baselines3 import TD3
    from stable_baselines3.common.noise import NormalActionNoise

    import aac_rl.envs  # noqa: F401  (registers aac_rl/PegInHole-v0)

    env = gym.make("aac_rl/PegInHole-v0")
    model = TD3(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=1_000_000,
        learning_starts=args.random_frames,
        batch_size=args.batch_size,
        tau=0.005,
        gamma=0.99,
        train_freq=(args.frames_per_batch, "step"),
        gradient_steps=args.frames_per_batch,
        policy_delay=2,
        target_policy_noise=0.2,
        target_noise_clip=0.2,
        action_noise=NormalActionNoise(np.zeros(6), 0.1 * np.ones(6)),
        policy_kwargs={"net_arch": list(args.hidden)},
        device="cpu",
        seed=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=args.frames)
    return args.frames / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=5_000)
    parser.add_argument("--random-frames", type=int, default=1_000)
    parser.add_argument("--frames-per-batch", type=int, default=10)
    parser.add_argument("--batch-size", type=int, default=200)
    parser.add_argument("--hidden", type=int, nargs="+", default=[400, 300])
    parser.add_argument("--only", choices=["td3", "aac", "sb3"], nargs="+")
    args = parser.parse_args()
    chosen = args.only or ["sb3", "td3", "aac"]
    print(f"torch threads: {torch.get_num_threads()}; {args.frames} frames, hidden {args.hidden}, "
          f"batch {args.batch_size}, {args.frames_per_batch} frames then as many updates")
    rates = {}
    with tempfile.TemporaryDirectory() as run_dir:
        for name in chosen:
            sb3 = name == "sb3"
            rates[name] = stable_baselines3_td3(args) if sb3 else ours(name, args, run_dir)
            print(f"{name:>4}: {rates[name]:7.1f} frames/s  ({args.frames / rates[name]:.0f} s)")
    if "sb3" in rates:
        for name in ("td3", "aac"):
            if name in rates:
                print(f"ours {name} / SB3 TD3: {rates[name] / rates['sb3']:.2f}x")


if __name__ == "__main__":
    main()
