"""Update speed of adInfoHRL (O = 2, 4, 6) beside TD3Loss, in the style of ``update_speed.py``.

One *update* is :meth:`AdInfoHRLAgent.update` on one replay batch: a critic step, and every
``policy_delay`` updates an option-policy step plus the soft target update. TD3Loss runs the
same loop (``update_speed.torchrl_update_fn``) on networks of the same size. Variants are timed
in interleaved rounds; the median over rounds of the mean time per update is reported, with the
ratio to TD3Loss; times are CPU seconds of this process unless ``--clock wall``.
``--option-network`` also times one option-network step (batch 50) and the
per-training advantage pass over a full on-policy buffer; the default schedule runs 4000 steps
every 5000 frames, i.e. 0.8 steps per collected frame.

    python benchmarks/update_speed_hrl.py                       # 256-256 nets, batch 256
    python benchmarks/update_speed_hrl.py --hidden 400 300      # the paper's networks
    python benchmarks/update_speed_hrl.py --option-network
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded
from torchrl.objectives import SoftUpdate, TD3Loss
from update_speed import (
    ACTION_DIM,
    CLOCKS,
    OBS_DIM,
    make_batch,
    time_call,
    time_variants,
    torchrl_update_fn,
)

from aac_rl.agents import make_actor, make_critic
from aac_rl.hrl import AdInfoHRLAgent, AdInfoHRLConfig, make_adinfohrl_loss

OPTION_COUNTS = (2, 4, 6)


def hrl_agent(
    hidden: list[int], spec: Bounded, num_options: int, policy_delay: int
) -> AdInfoHRLAgent:
    config = AdInfoHRLConfig(
        num_options=num_options,
        hidden_sizes=tuple(hidden),
        option_hidden_sizes=tuple(hidden),
        policy_delay=policy_delay,
    )
    loss = make_adinfohrl_loss(config, OBS_DIM, spec)
    return AdInfoHRLAgent(config, loss, spec, torch.device("cpu"))


def build_variants(
    hidden: list[int], spec: Bounded, policy_delay: int
) -> dict[str, Callable[[TensorDictBase], None]]:
    actor = make_actor(OBS_DIM, spec, hidden)
    critics = [make_critic(OBS_DIM, ACTION_DIM, hidden) for _ in range(2)]
    td3 = TD3Loss(actor, critics, action_spec=spec, loss_function="l2")
    td3.make_value_estimator(gamma=0.99)
    variants = {"TD3Loss": torchrl_update_fn(td3, SoftUpdate(td3, tau=0.005), policy_delay)}
    for num_options in OPTION_COUNTS:
        agent = hrl_agent(hidden, spec, num_options, policy_delay)
        variants[f"adInfoHRL O={num_options}"] = agent.update
    return variants


def option_network_costs(
    hidden: list[int], spec: Bounded, repeats: int, clock: Callable[[], float]
) -> dict[str, float]:
    """Seconds of one option-network step and of one advantage pass over 5000 frames."""
    costs = {}
    for num_options in OPTION_COUNTS:
        agent = hrl_agent(hidden, spec, num_options, policy_delay=2)
        buffer = make_batch(agent.config.option_update_every, spec)
        buffer.set(agent.loss.tensor_keys.behaviour_log_prob, torch.zeros(buffer.shape))
        costs[f"O={num_options} advantage pass (5000 frames)"] = time_call(
            lambda: agent.loss.add_advantage(buffer), max(1, repeats // 20), clock
        )
        minibatch = buffer[: agent.config.option_batch_size]

        def step() -> None:
            loss, _ = agent.loss.option_loss(minibatch)
            agent.option_optimizer.zero_grad(set_to_none=True)
            loss.backward()
            agent.option_optimizer.step()

        costs[f"O={num_options} option-network step (batch 50)"] = time_call(step, repeats, clock)
    return costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hidden", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--policy-delay", type=int, default=2)
    parser.add_argument("--updates-per-round", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu")
    parser.add_argument("--option-network", action="store_true")
    args = parser.parse_args()

    torch.manual_seed(0)
    torch.set_num_threads(args.threads)
    spec = Bounded(-1.0, 1.0, shape=(ACTION_DIM,))
    batch = make_batch(args.batch_size, spec)
    variants = build_variants(args.hidden, spec, args.policy_delay)
    clock = CLOCKS[args.clock]
    seconds = time_variants(variants, batch, args.updates_per_round, args.rounds, clock)

    print(
        f"hidden {args.hidden}, batch {args.batch_size}, policy_delay {args.policy_delay}, "
        f"{args.threads} thread(s), {args.clock} time, "
        f"median of {args.rounds} rounds x {args.updates_per_round}"
    )
    base = seconds["TD3Loss"]
    print(f"{'variant':<20} {'ms/update':>10} {'updates/s':>10} {'x TD3Loss':>10}")
    for name, s in seconds.items():
        print(f"{name:<20} {s * 1e3:>10.2f} {1 / s:>10.1f} {s / base:>10.2f}")

    if args.option_network:
        print("\noption network (ms):")
        costs = option_network_costs(args.hidden, spec, args.updates_per_round * 5, clock)
        for name, s in costs.items():
            print(f"  {name:<40} {s * 1e3:8.2f}")


if __name__ == "__main__":
    main()
