"""AACLoss and CriticSnapshotUpdater where TD3Loss and SoftUpdate go: a hand-written TD3 loop
(Collector + replay buffer) and TorchRL's own TD3Trainer."""

from __future__ import annotations

import pytest
import torch
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.envs import GymEnv
from torchrl.modules import AdditiveGaussianModule
from torchrl.trainers.algorithms.td3 import TD3OptimizationStepper, TD3Trainer

from aac_rl.agents import make_actor, make_critic
from aac_rl.objectives import AACLoss, CriticSnapshotUpdater


def test_a_few_hundred_frames_of_training_update_networks_targets_and_ring():
    torch.manual_seed(0)
    env = GymEnv("Pendulum-v1")
    env.set_seed(0)
    spec = env.action_spec_unbatched
    actor = make_actor(3, spec, (32, 32))
    critics = [make_critic(3, 1, (32, 32)) for _ in range(2)]
    loss = AACLoss(actor, critics, action_spec=spec, num_snapshots=3, snapshot_source="target")
    loss.make_value_estimator(gamma=0.99)
    updater = CriticSnapshotUpdater(loss, tau=0.05, snapshot_interval=2)
    critic_opt = torch.optim.Adam(loss.qvalue_network_params.values(True, True), lr=1e-3)
    actor_opt = torch.optim.Adam(loss.actor_network_params.values(True, True), lr=1e-3)
    exploration = AdditiveGaussianModule(spec, sigma_init=1.0, sigma_end=1.0, std=0.1)
    collector = Collector(
        env,
        TensorDictSequential(actor, exploration),
        frames_per_batch=50,
        total_frames=300,
        init_random_frames=100,
        auto_register_policy_transforms=False,  # the policy needs no env transform
    )
    buffer = ReplayBuffer(storage=LazyTensorStorage(1_000), batch_size=32)
    initial = {name: value.clone() for name, value in loss.state_dict().items()}
    probe = env.reset().select("observation")
    with torch.no_grad():
        initial_action = actor(probe.clone())["action"]

    updates = 0
    for batch in collector:
        buffer.extend(batch.reshape(-1))
        if len(buffer) < 100:
            continue
        for _ in range(10):
            updates += 1
            sample = buffer.sample()
            critic_loss, _ = loss.value_loss(sample)
            critic_opt.zero_grad()
            critic_loss.backward()
            critic_opt.step()
            if updates % 2 == 0:
                actor_loss, _ = loss.actor_loss(sample)
                actor_opt.zero_grad()
                actor_loss.backward()
                actor_opt.step()
                updater.step()
            assert torch.isfinite(critic_loss)
    collector.shutdown()

    assert updates == 50 and updater.num_snapshots_written == 12
    final = loss.state_dict()
    for prefix in (
        "actor_network_params.",
        "qvalue_network_params.",
        "target_actor_network_params.",
        "target_qvalue_network_params.",
        "snapshot_qvalue_network_params.",
    ):
        weights = [name for name in final if name.startswith(prefix) and "weight" in name]
        assert weights and all(not torch.equal(final[n], initial[n]) for n in weights), prefix
    # the module the collector ran is the one trained: the loss holds its parameters
    with torch.no_grad():
        assert not torch.equal(actor(probe.clone())["action"], initial_action)


@pytest.mark.filterwarnings("ignore:TD3Trainer is an experimental")
def test_torchrls_own_td3_trainer_runs_aac_unchanged():
    """TorchRL's TD3Trainer and TD3OptimizationStepper, with the two TD3 pieces swapped."""
    torch.manual_seed(0)
    env = GymEnv("Pendulum-v1")
    spec = env.action_spec_unbatched
    actor = make_actor(3, spec, (32, 32))
    critics = [make_critic(3, 1, (32, 32)) for _ in range(2)]
    loss = AACLoss(actor, critics, action_spec=spec, num_snapshots=3, snapshot_source="target")
    loss.make_value_estimator(gamma=0.99)
    updater = CriticSnapshotUpdater(loss, tau=0.05)
    exploration = AdditiveGaussianModule(spec, sigma_init=1.0, sigma_end=1.0, std=0.1)
    collector = Collector(
        env,
        TensorDictSequential(actor, exploration),
        frames_per_batch=50,
        total_frames=300,
        auto_register_policy_transforms=False,
    )
    stepper = TD3OptimizationStepper(
        torch.optim.Adam(loss.actor_network_params.values(True, True), lr=1e-3),
        torch.optim.Adam(loss.qvalue_network_params.values(True, True), lr=1e-3),
        policy_update_delay=2,
    )
    trainer = TD3Trainer(
        collector=collector,
        total_frames=300,
        frame_skip=1,
        optim_steps_per_batch=5,
        loss_module=loss,
        optimization_stepper=stepper,
        replay_buffer=ReplayBuffer(storage=LazyTensorStorage(1_000), batch_size=32),
        target_net_updater=updater,
        exploration_module=exploration,
        progress_bar=False,
        enable_logging=False,
    )
    ring_before = loss.snapshot_qvalue_network_params.data.clone()
    trainer.train()
    # TD3Trainer steps the target updater after every optimisation step: 6 batches x 5
    assert updater.counter == 30
    for slot in range(3):
        assert not torch.equal(
            loss.snapshot_qvalue_network_params[slot]["module", "0", "weight"],
            ring_before[slot]["module", "0", "weight"],
        )
