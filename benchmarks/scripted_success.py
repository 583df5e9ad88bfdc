"""Success rate of the scripted baseline on the nine paper settings (target: >= 95% each).

1/2/3 pegs x {f05_c1, f05_c05, f10_c1} (friction / clearance, see ``PAPER_SETTINGS``), with
the default +-1 mm hole position noise and 0.5 deg initial rotation noise. Run:

    OMP_NUM_THREADS=1 python benchmarks/scripted_success.py [--episodes 40] [--seed 0]

``--set key=value`` changes a field of ``PegInHoleConfig`` in every setting; with the training
presets' action mode and reward (configs/env/*.yaml) the baseline is the zero residual, i.e.
what a learnt residual policy is measured against in docs/RESULTS.md:

    python benchmarks/scripted_success.py --set action_mode=residual_force --set step_reward=-0.01

On the IRB 4600 arm, through its task-space impedance controller (docs/envs.md):

    python benchmarks/scripted_success.py --set robot=irb4600 --set action_mode=impedance
"""

from __future__ import annotations

import argparse

import torch
from omegaconf import OmegaConf

from aac_rl.envs import PAPER_SETTINGS, PegInHoleConfig
from aac_rl.envs.demo import run_scripted_demo


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a PegInHoleConfig field for every setting (repeatable)")
    args = parser.parse_args()
    changes = OmegaConf.to_container(OmegaConf.from_dotlist(args.set))
    torch.set_num_threads(1)
    print(f"{'pegs':>4} {'setting':>8} {'success':>8} {'return':>7} {'steps':>6} "
          f"{'peak force (N)':>14}   ({args.episodes} episodes each, seed {args.seed})")
    worst = 1.0
    for n_pegs in (1, 2, 3):
        for name in PAPER_SETTINGS:
            config = PegInHoleConfig.from_dict(
                {**PegInHoleConfig.from_setting(name, n_pegs=n_pegs).__dict__, **changes})
            r = run_scripted_demo(config, episodes=args.episodes, seed=args.seed)
            worst = min(worst, r["success_rate"])
            print(f"{n_pegs:>4} {name:>8} {r['success_rate']:>8.1%} {r['mean_return']:>7.2f} "
                  f"{r['mean_steps']:>6.1f} {r['peak_force']:>14.1f}")
    print(f"worst setting: {worst:.1%} (target >= 95%)")


if __name__ == "__main__":
    main()
