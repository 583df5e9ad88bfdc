"""Actor-Average-Critic on a dm_control suite task, in a plain TorchRL pipeline.

A self-contained TD3-style loop — ``Collector``, uniform replay buffer, ``AACLoss``,
``CriticSnapshotUpdater``, two Adam optimisers — to show that AACLoss drops into any TorchRL
pipeline where ``TD3Loss`` and ``SoftUpdate`` would go: put those two classes back (without
the snapshot arguments) and this is TD3. Nothing of aac_rl's trainer is used; the networks
are aac_rl's ``make_actor`` / ``make_critic`` (an MLP with tanh onto the action bounds, and a
Q(s, a) MLP).

    python examples/aac_dm_control.py                     # cartpole swingup, 50k frames
    python examples/aac_dm_control.py --frames 2000 --random-frames 1000 --eval-every 1000
    python examples/aac_dm_control.py --domain walker --task walk --frames 200000
"""

from __future__ import annotations

import argparse
import time

import torch
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.envs import CatTensors, Compose, DMControlEnv, DoubleToFloat, EnvBase, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import AdditiveGaussianModule

import aac_rl  # noqa: F401  (selects the headless MuJoCo GL backend before dm_control loads)
from aac_rl.agents import make_actor, make_critic
from aac_rl.objectives import AACLoss, CriticSnapshotUpdater


def make_env(domain: str, task: str, seed: int) -> EnvBase:
    """A dm_control suite task with its observation entries concatenated into one vector."""
    base = DMControlEnv(domain, task)
    env = TransformedEnv(
        base,
        Compose(
            DoubleToFloat(),  # dm_control returns float64 observations and action specs
            CatTensors(in_keys=list(base.observation_spec.keys()), out_key="observation"),
        ),
    )
    env.set_seed(seed)
    return env


def evaluate(env: EnvBase, policy: TensorDictSequential, episodes: int) -> float:
    """Mean undiscounted return of the deterministic policy (suite episodes last 1000 steps)."""
    returns = []
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        for _ in range(episodes):
            rollout = env.rollout(1000, policy)
            returns.append(rollout["next", "reward"].sum().item())
    return sum(returns) / len(returns)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--domain", default="cartpole")
    parser.add_argument("--task", default="swingup")
    parser.add_argument("--frames", type=int, default=50_000)
    parser.add_argument("--random-frames", type=int, default=5_000)
    parser.add_argument("--num-snapshots", type=int, default=5, help="K, critics averaged")
    parser.add_argument("--snapshot-source", choices=("online", "target"), default="target")
    parser.add_argument("--snapshot-interval", type=int, default=1)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--eval-every", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.manual_seed(args.seed)

    env = make_env(args.domain, args.task, args.seed)
    eval_env = make_env(args.domain, args.task, args.seed + 1)
    action_spec = env.action_spec_unbatched
    observation_dim = env.observation_spec["observation"].shape[-1]
    action_dim = action_spec.shape[-1]

    actor = make_actor(observation_dim, action_spec, (256, 256))
    critics = [make_critic(observation_dim, action_dim, (256, 256)) for _ in range(2)]
    loss = AACLoss(
        actor,
        critics,
        action_spec=action_spec,
        num_snapshots=args.num_snapshots,
        snapshot_source=args.snapshot_source,
        policy_noise=0.2,
        noise_clip=0.5,
        loss_function="l2",
    )
    loss.make_value_estimator(gamma=0.99)
    updater = CriticSnapshotUpdater(loss, tau=0.005, snapshot_interval=args.snapshot_interval)
    critic_optimizer = torch.optim.Adam(loss.qvalue_network_params.values(True, True), lr=3e-4)
    actor_optimizer = torch.optim.Adam(loss.actor_network_params.values(True, True), lr=3e-4)

    exploration_policy = TensorDictSequential(
        actor, AdditiveGaussianModule(action_spec, sigma_init=1.0, sigma_end=1.0, std=0.1)
    )
    collector = Collector(
        env,
        exploration_policy,
        frames_per_batch=10,
        total_frames=args.frames,
        init_random_frames=args.random_frames,
        auto_register_policy_transforms=False,  # the policy keeps no per-step state
    )
    buffer = ReplayBuffer(storage=LazyTensorStorage(args.frames), batch_size=args.batch_size)

    frames, updates, next_eval, start = 0, 0, args.eval_every, time.perf_counter()
    for batch in collector:
        buffer.extend(batch.reshape(-1))
        frames += batch.numel()
        if frames < args.random_frames:
            continue
        for _ in range(batch.numel()):  # one update per collected frame
            updates += 1
            sample = buffer.sample()
            critic_loss, _ = loss.value_loss(sample)
            critic_optimizer.zero_grad()
            critic_loss.backward()
            critic_optimizer.step()
            if updates % 2 == 0:  # TD3's policy delay: actor and targets every other step
                actor_loss, _ = loss.actor_loss(sample)
                actor_optimizer.zero_grad()
                actor_loss.backward()
                actor_optimizer.step()
                updater.step()  # soft targets + the snapshot ring
        if frames >= next_eval:
            next_eval += args.eval_every
            score = evaluate(eval_env, actor, episodes=2)
            elapsed = time.perf_counter() - start
            print(
                f"frames {frames:>7}  return {score:8.1f}  critic loss {critic_loss.item():8.3f}  "
                f"{frames / elapsed:6.1f} frames/s"
            )
    collector.shutdown()
    env.close()
    eval_env.close()


if __name__ == "__main__":
    main()
