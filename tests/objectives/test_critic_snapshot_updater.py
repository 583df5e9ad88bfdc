"""CriticSnapshotUpdater: when and what it writes into the ring, its targets, its state."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDictBase
from torchrl.objectives import TD3Loss

from aac_rl.objectives import AACLoss, CriticSnapshotUpdater

TAU = 0.1


def make(networks, action_spec, num_snapshots, source, interval=1):
    actor, critics = networks()
    loss = AACLoss(
        actor, critics, action_spec=action_spec, num_snapshots=num_snapshots, snapshot_source=source
    )
    return loss, CriticSnapshotUpdater(loss, tau=TAU, snapshot_interval=interval)


@torch.no_grad()
def perturb_online_critic(loss: AACLoss) -> None:
    """Stands in for a critic optimiser step, so every snapshot is distinguishable."""
    for param in loss.qvalue_network_params.values(True, True):
        param.add_(torch.randn_like(param))


def ring_slot(loss: AACLoss, index: int) -> TensorDictBase:
    return loss.snapshot_qvalue_network_params[index].data.clone()


@pytest.mark.parametrize("source", ["online", "target"])
def test_before_k_snapshots_the_unwritten_slots_hold_the_initial_critic(
    networks, action_spec, source
):
    loss, updater = make(networks, action_spec, num_snapshots=3, source=source)
    initial = loss.qvalue_network_params.data.clone()
    for slot in range(3):
        torch.testing.assert_close(ring_slot(loss, slot), initial, rtol=0, atol=0)

    perturb_online_critic(loss)
    updater.step()
    written = loss.snapshot_source_params.data.clone()
    assert not torch.equal(written["module", "0", "weight"], initial["module", "0", "weight"])
    torch.testing.assert_close(ring_slot(loss, 0), written, rtol=0, atol=0)
    for slot in (1, 2):
        torch.testing.assert_close(ring_slot(loss, slot), initial, rtol=0, atol=0)


@pytest.mark.parametrize("source", ["online", "target"])
def test_ring_overwrites_the_oldest_snapshot_every_interval(networks, action_spec, source):
    num_snapshots, interval = 2, 3
    loss, updater = make(networks, action_spec, num_snapshots, source, interval)
    snapshots = []
    for step in range(1, 3 * interval + 1):
        before = loss.snapshot_qvalue_network_params.data.clone()
        perturb_online_critic(loss)
        updater.step()
        if step % interval:
            torch.testing.assert_close(
                loss.snapshot_qvalue_network_params.data, before, rtol=0, atol=0
            )
        else:
            snapshots.append(loss.snapshot_source_params.data.clone())
    assert updater.num_snapshots_written == 3
    # the third snapshot replaced the first; the second is still there
    torch.testing.assert_close(ring_slot(loss, 0), snapshots[2], rtol=0, atol=0)
    torch.testing.assert_close(ring_slot(loss, 1), snapshots[1], rtol=0, atol=0)


def test_target_source_soft_updates_the_targets_before_snapshotting_the_critic(
    networks, action_spec
):
    loss, updater = make(networks, action_spec, num_snapshots=2, source="target")
    target_before = loss.target_qvalue_network_params.data.clone()
    actor_target_before = loss.target_actor_network_params.data.clone()
    perturb_online_critic(loss)
    with torch.no_grad():
        for param in loss.actor_network_params.values(True, True):
            if param.requires_grad:
                param.add_(1.0)
    updater.step()

    def soft(before: TensorDictBase, online: TensorDictBase) -> TensorDictBase:
        return before.apply(lambda t, s: t.lerp(s, TAU), online.data)

    expected_target = soft(target_before, loss.qvalue_network_params)
    torch.testing.assert_close(loss.target_qvalue_network_params.data, expected_target)
    torch.testing.assert_close(ring_slot(loss, 0), expected_target)
    torch.testing.assert_close(
        loss.target_actor_network_params.data,
        soft(actor_target_before, loss.actor_network_params),
    )


def test_online_source_keeps_no_target_critic(networks, action_spec):
    loss, updater = make(networks, action_spec, num_snapshots=2, source="online")
    assert "target_qvalue_network_params" not in dict(loss.named_children())
    assert "target_actor_network_params" in dict(loss.named_children())
    assert set(updater._targets.keys()) == {"target_actor_network_params"}


def test_state_dict_holds_the_progress_and_rejects_another_interval(networks, action_spec):
    loss, updater = make(networks, action_spec, num_snapshots=3, source="online", interval=2)
    for _ in range(5):
        updater.step()
    state = updater.state_dict()
    assert state["counter"] == 5 and state["snapshot_interval"] == 2

    _, resumed = make(networks, action_spec, num_snapshots=3, source="online", interval=2)
    resumed.load_state_dict(state)
    assert resumed.counter == 5 and resumed.num_snapshots_written == 2

    _, other = make(networks, action_spec, num_snapshots=3, source="online", interval=1)
    with pytest.raises(ValueError, match="snapshot_interval"):
        other.load_state_dict(state)


def test_bad_arguments_are_rejected(networks, action_spec):
    actor, critics = networks()
    with pytest.raises(ValueError, match="AACLoss"):
        CriticSnapshotUpdater(TD3Loss(actor, critics, action_spec=action_spec), tau=TAU)
    loss = AACLoss(*networks(), action_spec=action_spec)
    for interval in (0, 1.5, True):
        with pytest.raises(ValueError, match="snapshot_interval"):
            CriticSnapshotUpdater(loss, tau=TAU, snapshot_interval=interval)
    with pytest.raises(ValueError, match="tau or eps"):
        CriticSnapshotUpdater(loss, tau=TAU, eps=1 - TAU)
    # online snapshots without a target actor: nothing to soft-update, said by field
    no_targets = AACLoss(*networks(), action_spec=action_spec, delay_actor=False)
    with pytest.raises(ValueError, match="delay_actor=False"):
        CriticSnapshotUpdater(no_targets, tau=TAU)
