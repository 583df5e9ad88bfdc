"""Update speed of TD3Loss, AACLoss (K = 2, 3, 5, 10), adInfoHRL (O = 2, 4, 6) and a
plain-PyTorch TD3 floor.

All variants run in one process on the same actor/critic networks (``make_actor`` /
``make_critic``) and the same replay batch. One *update* is what a training loop does per
replay sample: a critic step, and every ``policy_delay`` updates an actor step plus the target
(or snapshot) updater step; for adInfoHRL, ``AdInfoHRLAgent.update``: a critic step and every
``policy_delay`` updates an option-policy step plus the soft target update. Variants are timed
in interleaved rounds so that load from other processes hits them alike; for each variant the
least disturbed round (the minimum over rounds of the mean time per update) is reported, with
the ratio to TD3Loss. Times are CPU seconds of this process by default (``--clock cpu``): on a
shared machine, wall time mostly measures the other processes.

    python benchmarks/update_speed.py                       # 256-256 nets, batch 256
    python benchmarks/update_speed.py --hidden 400 300      # the paper's networks
    python benchmarks/update_speed.py --breakdown           # where AAC's extra time goes
    python benchmarks/update_speed.py --option-network      # adInfoHRL's option-network cost

``--option-network`` times one option-network step (batch 50); the default schedule runs 4000
steps every 5000 frames, i.e. 0.8 steps per collected frame, plus one advantage pass over the
on-policy buffer per training.
"""

from __future__ import annotations

import argparse
import copy
import time
from collections.abc import Callable
from functools import partial

import torch
from tensordict import TensorDict, TensorDictBase
from torch import nn
from torchrl.data import Bounded
from torchrl.objectives import SoftUpdate, TD3Loss
from torchrl.objectives.utils import TargetNetUpdater

from aac_rl.agents import make_actor, make_critic
from aac_rl.hrl import AdInfoHRLAgent, AdInfoHRLConfig, make_adinfohrl_loss
from aac_rl.objectives import AACLoss, CriticSnapshotUpdater

OBS_DIM, ACTION_DIM = 12, 6  # the peg-in-hole task's state and action
SNAPSHOT_COUNTS = (2, 3, 5, 10)
OPTION_COUNTS = (2, 4, 6)


def make_batch(batch_size: int, spec: Bounded) -> TensorDict:
    return TensorDict(
        {
            "observation": torch.randn(batch_size, OBS_DIM),
            "action": spec.rand((batch_size,)),
            ("next", "observation"): torch.randn(batch_size, OBS_DIM),
            ("next", "reward"): torch.randn(batch_size, 1),
            ("next", "done"): torch.zeros(batch_size, 1, dtype=torch.bool),
            ("next", "terminated"): torch.zeros(batch_size, 1, dtype=torch.bool),
        },
        [batch_size],
    )


def torchrl_update_fn(
    loss: TD3Loss, updater: TargetNetUpdater, policy_delay: int
) -> Callable[[TensorDictBase], None]:
    """The update of a TorchRL TD3-style loop (as in the agents' ``update``)."""
    critic_opt = torch.optim.Adam(loss.qvalue_network_params.values(True, True), lr=1e-3)
    actor_opt = torch.optim.Adam(loss.actor_network_params.values(True, True), lr=1e-3)
    num_updates = 0

    def update(batch: TensorDictBase) -> None:
        nonlocal num_updates
        num_updates += 1
        critic_loss, _ = loss.value_loss(batch)
        critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        critic_opt.step()
        if num_updates % policy_delay == 0:
            actor_loss, _ = loss.actor_loss(batch)
            actor_opt.zero_grad(set_to_none=True)
            actor_loss.backward()
            actor_opt.step()
            updater.step()

    return update


def plain_td3_update_fn(
    actor: nn.Module, critics: list[nn.Module], spec: Bounded, policy_delay: int
) -> Callable[[TensorDictBase], None]:
    """TD3 in plain PyTorch on the same modules' weights: the floor of any TD3 update."""
    actor_mlp = copy.deepcopy(actor[0].module)  # observation -> pre-tanh action
    q_mlps = [copy.deepcopy(c.module) for c in critics]
    actor_target = copy.deepcopy(actor_mlp).requires_grad_(False)
    q_targets = [copy.deepcopy(q).requires_grad_(False) for q in q_mlps]
    low, high = spec.space.low, spec.space.high
    scale, shift = (high - low) / 2, (high + low) / 2
    critic_params = [p for q in q_mlps for p in q.parameters()]
    critic_opt = torch.optim.Adam(critic_params, lr=1e-3)
    actor_opt = torch.optim.Adam(actor_mlp.parameters(), lr=1e-3)
    online = [*actor_mlp.parameters(), *critic_params]
    targets = [*actor_target.parameters(), *(p for q in q_targets for p in q.parameters())]
    num_updates = 0

    def act(net: nn.Module, obs: torch.Tensor) -> torch.Tensor:
        return torch.tanh(net(obs)) * scale + shift

    def update(batch: TensorDictBase) -> None:
        nonlocal num_updates
        num_updates += 1
        obs, action = batch["observation"], batch["action"]
        next_obs, reward = batch["next", "observation"], batch["next", "reward"]
        not_done = (~batch["next", "terminated"]).float()
        with torch.no_grad():
            noise = (torch.randn_like(action) * 0.2).clamp(-0.2, 0.2)
            next_action = (act(actor_target, next_obs) + noise).clamp(low, high)
            next_input = torch.cat([next_obs, next_action], -1)
            next_q = torch.min(*(q(next_input) for q in q_targets))
            target = reward + 0.99 * not_done * next_q
        sa = torch.cat([obs, action], -1)
        critic_loss = sum(nn.functional.mse_loss(q(sa), target) for q in q_mlps)
        critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        critic_opt.step()
        if num_updates % policy_delay == 0:
            actor_loss = -q_mlps[0](torch.cat([obs, act(actor_mlp, obs)], -1)).mean()
            actor_opt.zero_grad(set_to_none=True)
            actor_loss.backward()
            actor_opt.step()
            with torch.no_grad():
                torch._foreach_lerp_(targets, online, 0.005)

    return update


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
    hidden: list[int], spec: Bounded, policy_delay: int, deactivate_vmap: bool
) -> dict[str, Callable[[TensorDictBase], None]]:
    actor = make_actor(OBS_DIM, spec, hidden)
    critics = [make_critic(OBS_DIM, ACTION_DIM, hidden) for _ in range(2)]
    common = dict(
        action_spec=spec,
        policy_noise=0.2,
        noise_clip=0.2,
        loss_function="l2",
        deactivate_vmap=deactivate_vmap,
    )

    def fresh() -> tuple[nn.Module, list[nn.Module]]:
        # every variant trains its own copy of the same initial weights
        return copy.deepcopy(actor), [copy.deepcopy(c) for c in critics]

    td3 = TD3Loss(*fresh(), **common)
    td3.make_value_estimator(gamma=0.99)
    variants = {"TD3Loss": torchrl_update_fn(td3, SoftUpdate(td3, tau=0.005), policy_delay)}
    for k in SNAPSHOT_COUNTS:
        aac = AACLoss(*fresh(), num_snapshots=k, snapshot_source="target", **common)
        aac.make_value_estimator(gamma=0.99)
        updater = CriticSnapshotUpdater(aac, tau=0.005)
        variants[f"AACLoss K={k}"] = torchrl_update_fn(aac, updater, policy_delay)
    for num_options in OPTION_COUNTS:
        agent = hrl_agent(hidden, spec, num_options, policy_delay)
        variants[f"adInfoHRL O={num_options}"] = agent.update
    variants["plain PyTorch TD3"] = plain_td3_update_fn(*fresh(), spec, policy_delay)
    return variants


CLOCKS: dict[str, Callable[[], float]] = {"cpu": time.process_time, "wall": time.perf_counter}


def time_variants(
    variants: dict[str, Callable[[TensorDictBase], object]],
    batch: TensorDictBase,
    updates_per_round: int,
    rounds: int,
    clock: Callable[[], float],
) -> dict[str, float]:
    """Minimum over interleaved rounds of the mean seconds per update."""
    for update in variants.values():  # warm-up: allocator, Adam state, caches
        for _ in range(10):
            update(batch)
    per_round: dict[str, list[float]] = {name: [] for name in variants}
    for _ in range(rounds):
        for name, update in variants.items():
            start = clock()
            for _ in range(updates_per_round):
                update(batch)
            per_round[name].append((clock() - start) / updates_per_round)
    return {name: min(times) for name, times in per_round.items()}


def snapshot_mlps_by_bmm(params: TensorDictBase, inputs: torch.Tensor) -> torch.Tensor:
    """The same stacked critics as one ``baddbmm`` per layer: the floor for their evaluation.

    Hand-written for torchrl's MLP layout (Linear, ReLU, ..., Linear) and nothing else, which
    is why AACLoss uses vmap; this only measures what vmap costs on top.
    """
    layers = sorted(params["module"].keys(), key=int)
    out = inputs.expand(params.shape[0], *inputs.shape)
    for i, layer in enumerate(layers):
        weight, bias = params["module", layer, "weight"], params["module", layer, "bias"]
        out = torch.baddbmm(bias.unsqueeze(1), out, weight.transpose(1, 2))
        if i < len(layers) - 1:
            out = out.relu_()
    return out


def breakdown(
    hidden: list[int], spec: Bounded, batch: TensorDictBase
) -> dict[str, Callable[[TensorDictBase], object]]:
    """Forward-only pieces of what differs between a TD3Loss and an AACLoss critic step."""
    actor = make_actor(OBS_DIM, spec, hidden)
    critics = [make_critic(OBS_DIM, ACTION_DIM, hidden) for _ in range(2)]
    common = dict(action_spec=spec, policy_noise=0.2, noise_clip=0.2, loss_function="l2")
    critic_input = torch.cat([batch["observation"], batch["action"]], -1)
    noise = torch.zeros_like(batch["action"])
    td3 = TD3Loss(actor, critics, **common)
    td3.make_value_estimator(gamma=0.99)
    SoftUpdate(td3, tau=0.005)
    pieces: dict[str, Callable[[TensorDictBase], object]] = {
        "one critic MLP forward (plain nn.Module)": lambda _: critics[0].module(critic_input),
        "TD3Loss.value_loss": td3.value_loss,
    }
    for k in SNAPSHOT_COUNTS:
        aac = AACLoss(actor, critics, num_snapshots=k, snapshot_source="target", **common)
        aac.make_value_estimator(gamma=0.99)
        CriticSnapshotUpdater(aac, tau=0.005)
        pieces[f"AACLoss K={k} value_loss"] = aac.value_loss
        # the K x 2 critics at the smoothed target action, in one vmapped call
        pieces[f"AACLoss K={k} snapshot target ({2 * k} critics)"] = partial(
            aac._snapshot_next_state_value, noise=noise
        )
        pieces[f"  same {2 * k} critics, hand-written baddbmm"] = partial(
            lambda _, params: snapshot_mlps_by_bmm(params, critic_input),
            params=aac.snapshot_qvalue_network_params.flatten(0, 1).data,
        )
    return pieces


def option_network_pieces(
    hidden: list[int], spec: Bounded
) -> dict[str, Callable[[TensorDictBase], None]]:
    """One option-network gradient step of adInfoHRL per O, on its own advantage-weighted
    on-policy minibatch (the batch handed to each piece is ignored)."""
    pieces: dict[str, Callable[[TensorDictBase], None]] = {}
    for num_options in OPTION_COUNTS:
        agent = hrl_agent(hidden, spec, num_options, policy_delay=2)
        buffer = make_batch(agent.config.option_update_every, spec)
        buffer.set(agent.loss.tensor_keys.behaviour_log_prob, torch.zeros(buffer.shape))
        agent.loss.add_advantage(buffer)
        minibatch = buffer[: agent.config.option_batch_size]

        def step(_: TensorDictBase, agent=agent, minibatch=minibatch) -> None:
            loss, _ = agent.loss.option_loss(minibatch)
            agent.option_optimizer.zero_grad(set_to_none=True)
            loss.backward()
            agent.option_optimizer.step()

        pieces[f"O={num_options} option-network step (batch 50)"] = step
    return pieces


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hidden", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--policy-delay", type=int, default=2)
    parser.add_argument("--updates-per-round", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=11)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu")
    parser.add_argument("--breakdown", action="store_true")
    parser.add_argument("--option-network", action="store_true")
    parser.add_argument(
        "--deactivate-vmap", action="store_true", help="TorchRL's loop over critics, not vmap"
    )
    args = parser.parse_args()

    torch.manual_seed(0)
    torch.set_num_threads(args.threads)
    spec = Bounded(-1.0, 1.0, shape=(ACTION_DIM,))
    batch = make_batch(args.batch_size, spec)
    variants = build_variants(args.hidden, spec, args.policy_delay, args.deactivate_vmap)
    clock = CLOCKS[args.clock]
    seconds = time_variants(variants, batch, args.updates_per_round, args.rounds, clock)

    print(
        f"hidden {args.hidden}, batch {args.batch_size}, policy_delay {args.policy_delay}, "
        f"{args.threads} thread(s), {args.clock} time, "
        f"{'loop' if args.deactivate_vmap else 'vmap'} over critics, "
        f"best of {args.rounds} rounds x {args.updates_per_round}"
    )
    base = seconds["TD3Loss"]
    print(f"{'variant':<20} {'ms/update':>10} {'updates/s':>10} {'x TD3Loss':>10}")
    for name, s in seconds.items():
        print(f"{name:<20} {s * 1e3:>10.2f} {1 / s:>10.1f} {s / base:>10.2f}")

    if args.breakdown:
        print("\nforward only, no grad (ms per call):")
        pieces = breakdown(args.hidden, spec, batch)
        with torch.no_grad():
            piece_seconds = time_variants(pieces, batch, args.updates_per_round, args.rounds, clock)
        for piece, s in piece_seconds.items():
            print(f"  {piece:<44} {s * 1e3:7.2f}")

    if args.option_network:
        print("\noption network (ms):")
        pieces = option_network_pieces(args.hidden, spec)
        piece_seconds = time_variants(pieces, batch, args.updates_per_round, args.rounds, clock)
        for name, s in piece_seconds.items():
            print(f"  {name:<44} {s * 1e3:7.2f}")


if __name__ == "__main__":
    main()
