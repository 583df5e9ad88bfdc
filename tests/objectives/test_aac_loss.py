"""AACLoss: its target against TD3's and against a hand computation, keys, state, devices."""

from __future__ import annotations

import pytest
import torch
import torch._inductor.config
from tensordict import TensorDict, TensorDictBase
from torchrl.objectives import HardUpdate, SoftUpdate, TD3Loss

from aac_rl.objectives import AACLoss, CriticSnapshotUpdater

GAMMA = 0.9

# Losses built here without an updater make TorchRL warn that targets are not being updated.
pytestmark = pytest.mark.filterwarnings("ignore:No target network updater")


def make_aac(networks, action_spec, **kwargs) -> AACLoss:
    actor, critics = networks()
    loss = AACLoss(actor, critics, action_spec=action_spec, loss_function="l2", **kwargs)
    loss.make_value_estimator(gamma=GAMMA)
    return loss


def train_step(loss, updater, optimizers, batch: TensorDictBase, seed: int) -> TensorDictBase:
    """One TD3-style step (critic, actor, targets); the seed fixes the smoothing noise."""
    critic_opt, actor_opt = optimizers
    torch.manual_seed(seed)
    critic_loss, info = loss.value_loss(batch)
    critic_opt.zero_grad()
    critic_loss.backward()
    critic_opt.step()
    actor_loss, _ = loss.actor_loss(batch)
    actor_opt.zero_grad()
    actor_loss.backward()
    actor_opt.step()
    updater.step()
    return TensorDict(loss_qvalue=critic_loss.detach(), target_value=info["target_value"])


def adam_pair(loss) -> tuple[torch.optim.Adam, torch.optim.Adam]:
    return (
        torch.optim.Adam(loss.qvalue_network_params.values(True, True), lr=1e-2),
        torch.optim.Adam(loss.actor_network_params.values(True, True), lr=1e-2),
    )


@pytest.mark.filterwarnings("ignore:Found an eps value < 0.5")
@pytest.mark.parametrize(
    ("source", "tau", "td3_updater"),
    [
        # K = 1 online snapshot per step, actor copied too (tau = 1): TD3 with hard updates
        ("online", 1.0, lambda loss: HardUpdate(loss, value_network_update_interval=1)),
        # K = 1 snapshot of the soft target per step is the soft target itself: plain TD3
        ("target", 0.1, lambda loss: SoftUpdate(loss, tau=0.1)),
    ],
    ids=["online-vs-hard-update", "target-vs-soft-update"],
)
def test_a_single_snapshot_every_step_is_td3(
    networks, action_spec, batch, source, tau, td3_updater
):
    actor, critics = networks()
    td3 = TD3Loss(actor, critics, action_spec=action_spec, loss_function="l2")
    td3.make_value_estimator(gamma=GAMMA)
    td3_target_updater = td3_updater(td3)
    aac = make_aac(networks, action_spec, num_snapshots=1, snapshot_source=source)
    aac_updater = CriticSnapshotUpdater(aac, tau=tau, snapshot_interval=1)
    td3_opts, aac_opts = adam_pair(td3), adam_pair(aac)

    for step in range(5):
        expected = train_step(td3, td3_target_updater, td3_opts, batch, seed=step)
        got = train_step(aac, aac_updater, aac_opts, batch, seed=step)
        torch.testing.assert_close(got, expected, rtol=0, atol=0)
    torch.testing.assert_close(aac.qvalue_network_params.data, td3.qvalue_network_params.data)
    torch.testing.assert_close(
        aac.snapshot_qvalue_network_params[0].data, td3.target_qvalue_network_params.data
    )


def mlp_by_hand(params: TensorDictBase, inputs: torch.Tensor) -> torch.Tensor:
    """Linear-ReLU-...-Linear evaluated from raw weight tensors (ValueOperator > MLP layout)."""
    layers = sorted(params["module"].keys(), key=int)
    out = inputs
    for i, layer in enumerate(layers):
        out = out @ params["module", layer, "weight"].T + params["module", layer, "bias"]
        if i < len(layers) - 1:
            out = out.relu()
    return out.squeeze(-1)


@pytest.mark.parametrize("reduction", ["mean_of_min", "min_of_mean"])
def test_target_is_the_hand_computed_snapshot_average(networks, action_spec, batch, reduction):
    num_snapshots = 3
    aac = make_aac(
        networks,
        action_spec,
        num_snapshots=num_snapshots,
        snapshot_reduction=reduction,
        policy_noise=0.0,  # the target action is then exactly the target actor's
    )
    generator = torch.Generator().manual_seed(2)
    ring = aac.snapshot_qvalue_network_params
    for key, value in ring.items(True, True):
        value.copy_(torch.randn(value.shape, generator=generator))

    with torch.no_grad():
        next_obs = batch["next", "observation"]
        next_action = aac.actor_network(batch["next"].select("observation"))["action"]
        inputs = torch.cat([next_obs, next_action], -1)
        q = torch.stack(
            [
                torch.stack([mlp_by_hand(ring[k, i], inputs) for i in range(2)])
                for k in range(num_snapshots)
            ]
        )  # [K, 2, batch]
        if reduction == "mean_of_min":
            next_value = q.min(1).values.mean(0)
        else:
            next_value = q.mean(0).min(0).values
        not_terminated = (~batch["next", "terminated"]).float().squeeze(-1)
        expected = batch["next", "reward"].squeeze(-1) + GAMMA * not_terminated * next_value

        _, info = aac.value_loss(batch)
    torch.testing.assert_close(info["target_value"], expected)
    torch.testing.assert_close(info["next_state_value"], next_value)


def test_forward_matches_td3_outputs(networks, action_spec, batch):
    """Same output entries as TD3Loss, so TD3 loops and loggers keep working."""
    actor, critics = networks()
    td3 = TD3Loss(actor, critics, action_spec=action_spec)
    td3.make_value_estimator(gamma=GAMMA)
    aac = make_aac(networks, action_spec)
    assert set(aac(batch.clone()).keys()) == set(td3(batch.clone()).keys())
    assert aac.out_keys == td3.out_keys
    data = batch.clone()
    aac(data)
    assert data["td_error"].shape == batch.shape  # priority for prioritized replay, as TD3


def test_set_keys_with_renamed_entries(networks, action_spec, batch):
    aac = make_aac(networks, action_spec, num_snapshots=2)
    renamed = make_aac(networks, action_spec, num_snapshots=2)
    renamed.set_keys(reward="rew", done="finished", terminated="ended", priority="prio")
    data = batch.clone()
    data.rename_key_(("next", "reward"), ("next", "rew"))
    data.rename_key_(("next", "done"), ("next", "finished"))
    data.rename_key_(("next", "terminated"), ("next", "ended"))

    torch.manual_seed(3)
    expected = aac(batch.clone())
    torch.manual_seed(3)
    got = renamed(data)
    torch.testing.assert_close(got, expected)
    assert "prio" in data.keys()
    assert ("next", "rew") in renamed.in_keys and ("next", "reward") not in renamed.in_keys


def test_ring_is_a_checkpointed_buffer_that_moves_with_the_module(networks, action_spec):
    aac = make_aac(networks, action_spec, num_snapshots=4)
    ring = aac.snapshot_qvalue_network_params
    assert ring.batch_size == torch.Size([4, 2])
    ring_ids = {id(t) for t in ring.values(True, True)}
    assert not ring_ids & {id(p) for p in aac.parameters()}  # never optimised
    assert any(name.startswith("snapshot_qvalue_network_params.") for name in aac.state_dict())

    aac.to(torch.float64)
    ring = aac.snapshot_qvalue_network_params
    assert all(t.dtype == torch.float64 for t in ring.values(True, True))
    # the flattened view used by the batched evaluation is rebuilt after the cast
    flat = aac._cached_flat_snapshot_params
    assert flat.batch_size == torch.Size([8])
    assert all(t.dtype == torch.float64 for t in flat.values(True, True))


def test_state_dict_round_trip_restores_the_ring_exactly(networks, action_spec, batch):
    source = make_aac(networks, action_spec, num_snapshots=3, snapshot_source="target")
    updater = CriticSnapshotUpdater(source, tau=0.1, snapshot_interval=1)
    opts = adam_pair(source)
    for step in range(4):  # more steps than slots: the ring has wrapped
        train_step(source, updater, opts, batch, seed=step)

    torch.manual_seed(123)  # a different initialisation everywhere
    restored = make_aac(networks, action_spec, num_snapshots=3, snapshot_source="target")
    with torch.no_grad():
        for value in restored.snapshot_qvalue_network_params.values(True, True):
            value.normal_()
    restored_updater = CriticSnapshotUpdater(restored, tau=0.1, snapshot_interval=1)
    restored.load_state_dict(source.state_dict())
    restored_updater.load_state_dict(updater.state_dict())

    torch.testing.assert_close(
        restored.snapshot_qvalue_network_params.data,
        source.snapshot_qvalue_network_params.data,
        rtol=0,
        atol=0,
    )
    # the two continue identically, including where the next snapshot is written
    for step in range(4, 6):
        updater.step()
        restored_updater.step()
        torch.manual_seed(step)
        expected, _ = source.value_loss(batch)
        torch.manual_seed(step)
        got, _ = restored.value_loss(batch)
        torch.testing.assert_close(got, expected, rtol=0, atol=0)
    torch.testing.assert_close(
        restored.snapshot_qvalue_network_params.data,
        source.snapshot_qvalue_network_params.data,
        rtol=0,
        atol=0,
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"num_snapshots": 0}, "num_snapshots"),
        ({"num_snapshots": 2.0}, "num_snapshots"),
        ({"num_snapshots": True}, "num_snapshots"),
        ({"snapshot_source": "ema"}, "snapshot_source"),
        ({"snapshot_reduction": "median"}, "snapshot_reduction"),
    ],
)
def test_bad_options_are_rejected_before_any_work(networks, action_spec, kwargs, message):
    with pytest.raises(ValueError, match=message):
        make_aac(networks, action_spec, **kwargs)


def test_store_snapshot_rejects_an_index_outside_the_ring(networks, action_spec):
    aac = make_aac(networks, action_spec, num_snapshots=2)
    with pytest.raises(IndexError, match=r"\[0, 2\)"):
        aac.store_snapshot(2)


@pytest.mark.parametrize(
    "backend",
    [
        # aot_eager traces forward and backward exactly as inductor does, without the C++
        # build (inductor takes ~25 s on 2 cores for this tiny loss: slow-marked).
        "aot_eager",
        pytest.param("inductor", marks=pytest.mark.slow),
    ],
)
# inductor draws its own random numbers unless told to fall back to eager's generator
@torch._inductor.config.patch(fallback_random=True)
def test_compiled_loss_agrees_with_eager(networks, action_spec, batch, backend):
    torch._dynamo.reset()
    aac = make_aac(networks, action_spec, num_snapshots=3, snapshot_source="target")
    CriticSnapshotUpdater(aac, tau=0.005)
    compiled = torch.compile(aac, backend=backend, fullgraph=True)  # no graph break either

    def loss_and_grads(loss_fn):
        torch.manual_seed(4)
        out = loss_fn(batch.clone())
        params = [p for p in aac.parameters() if p.requires_grad]
        grads = torch.autograd.grad(out["loss_qvalue"] + out["loss_actor"], params)
        return out.detach(), grads

    expected, expected_grads = loss_and_grads(aac)
    got, got_grads = loss_and_grads(compiled)
    torch.testing.assert_close(got, expected)
    torch.testing.assert_close(got_grads, expected_grads)


def test_the_python_loop_fallback_gives_the_batched_target(networks, action_spec, batch):
    """``deactivate_vmap=True`` (TorchRL's loop over critics) computes the same target."""
    batched = make_aac(networks, action_spec, num_snapshots=3)
    looped = make_aac(networks, action_spec, num_snapshots=3, deactivate_vmap=True)
    with torch.no_grad():
        for value in batched.snapshot_qvalue_network_params.values(True, True):
            value.normal_()
        looped.snapshot_qvalue_network_params.update_(batched.snapshot_qvalue_network_params)
    torch.manual_seed(5)
    _, expected = batched.value_loss(batch)
    torch.manual_seed(5)
    _, got = looped.value_loss(batch)
    torch.testing.assert_close(got["target_value"], expected["target_value"])
