"""Does anything reach the fixture in the arm's joint-space action (paper eq. 8)?

For 1, 2 and 3 pegs on the IRB 4600 arm in ``action_mode="joint_pd"``: the zero action (the
untrained zero-initialised actor) and Gaussian noise around it (TD3's exploration), 20 episodes
each; prints success, how many episodes touch the fixture (peak contact force above the pegs'
weight + 2 N) and the lowest tip height reached. Run:

    OMP_NUM_THREADS=1 python benchmarks/joint_pd_exploration.py [--episodes 20] [--seed 0]
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from aac_rl.envs import PegInHoleConfig, make_env


def _gaussian(shape: torch.Size, sigma: float, generator: torch.Generator):
    """The zero-initialised actor plus TD3-style exploration noise, clipped to [-1, 1]."""

    def policy(td):
        noise = torch.randn(shape, generator=generator) * sigma
        return td.set("action", noise.clamp(-1.0, 1.0))

    return policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise", type=float, nargs="+", default=[0.0, 0.1, 0.5])
    args = parser.parse_args()
    torch.set_num_threads(1)
    for n_pegs in (1, 2, 3):
        config = PegInHoleConfig(robot="irb4600", action_mode="joint_pd", n_pegs=n_pegs,
                                 step_reward=-0.01)
        env = make_env(config, seed=args.seed)
        generator = torch.Generator().manual_seed(args.seed)
        weight = n_pegs * config.peg_mass_kg * 9.81
        for sigma in args.noise:
            policy = _gaussian(env.action_spec.shape, sigma, generator)
            success = touched = 0
            lowest = []
            for _ in range(args.episodes):
                td = env.rollout(config.episode_steps, policy=policy)
                success += bool(td["next", "success"][-1])
                touched += bool((td["next", "max_force"] > weight + 2.0).any())
                lowest.append(float(td["next", "observation"][:, 2].min()))
            print(f"pegs {n_pegs} noise {sigma:>4}: success {success}/{args.episodes}, touch "
                  f"{touched}/{args.episodes}, lowest tip z {min(lowest):+.1f} mm (median "
                  f"{np.median(lowest):+.1f})", flush=True)


if __name__ == "__main__":
    main()
