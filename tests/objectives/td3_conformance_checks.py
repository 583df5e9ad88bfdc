"""Checks of AACLoss's drop-in promise for TD3Loss, run as a script in a fresh interpreter.

``python tests/objectives/td3_conformance_checks.py CHECK [CHECK ...]`` runs the named checks
in order and exits non-zero on the first failure; ``test_aac_td3_conformance.py`` starts one
such process per group of checks. A fresh process matters: tensordict turns a loss class's
``out_keys`` list into a property only when that class is first instantiated, so what works
depends on which losses the process has built before (issue 14). Each check therefore builds
its AACLoss before any TD3Loss it compares against, and the first group asserts that no
TD3Loss has been built at all.

Every comparison is AACLoss with one snapshot of the soft target critic (K = 1,
``snapshot_source="target"``) against TD3Loss on copies of the same networks, with the same
seeds: the single snapshot *is* TD3's target critic, so the outputs must be identical
(``rtol=0, atol=0``), not merely close.
"""

from __future__ import annotations

import copy
import dataclasses
import io
import sys
import warnings
from collections.abc import Callable

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.data import Bounded, Composite
from torchrl.modules import MLP, Actor, ValueOperator
from torchrl.objectives import SoftUpdate, TD3Loss, ValueEstimators
from torchrl.trainers import TargetNetUpdaterHook

from aac_rl.objectives import AACLoss, CriticSnapshotUpdater

OBS, ACT, BATCH = 3, 2, (8,)
LOSS_KEYS = ["loss_actor", "loss_qvalue"]
# A loss built without an updater warns that its targets are not updated; only the updater
# check below looks at that warning.
warnings.filterwarnings("ignore", message="No target network updater")

CHECKS: dict[str, Callable[[], None]] = {}


def check(func: Callable[[], None]) -> Callable[[], None]:
    CHECKS[func.__name__] = func
    return func


def assert_equal(got, expected) -> None:
    torch.testing.assert_close(got, expected, rtol=0, atol=0)


def make_networks(
    *, obs_key="observation", action_key="action", value_key="state_action_value", seed=0
) -> tuple[Actor, list[ValueOperator], Bounded]:
    """A tanh MLP actor and two MLP critics, as a TorchRL user would write them."""
    torch.manual_seed(seed)
    spec = Bounded(-1.0, 1.0, shape=(ACT,))
    actor = Actor(
        nn.Sequential(MLP(in_features=OBS, out_features=ACT, num_cells=[16]), nn.Tanh()),
        in_keys=[obs_key],
        out_keys=[action_key],
        spec=spec,
    )
    critics = [
        ValueOperator(
            MLP(in_features=OBS + ACT, out_features=1, num_cells=[16]),
            in_keys=[obs_key, action_key],
            out_keys=[value_key],
        )
        for _ in range(2)
    ]
    return actor, critics, spec


def make_aac(actor, critics, spec, **kwargs) -> AACLoss:
    return AACLoss(
        actor, critics, action_spec=spec, num_snapshots=1, snapshot_source="target", **kwargs
    )


def make_pair(network_keys: dict | None = None, **kwargs) -> tuple[AACLoss, TD3Loss]:
    """AACLoss (K = 1, target snapshots) and TD3Loss on copies of one initialisation.

    The AACLoss is built first, so TD3Loss's construction cannot prepare anything for it.
    """
    actor, critics, spec = make_networks(**(network_keys or {}))
    aac = make_aac(copy.deepcopy(actor), [copy.deepcopy(c) for c in critics], spec, **kwargs)
    td3 = TD3Loss(actor, critics, action_spec=spec, **kwargs)
    return aac, td3


def make_batch(
    batch_size=BATCH,
    *,
    obs_key="observation",
    action_key="action",
    reward_key="reward",
    done_key="done",
    terminated_key="terminated",
) -> TensorDict:
    """Transitions with a quarter of them terminal."""
    generator = torch.Generator().manual_seed(1)
    terminated = torch.rand(*batch_size, 1, generator=generator) < 0.25
    return TensorDict(
        {
            obs_key: torch.randn(*batch_size, OBS, generator=generator),
            action_key: torch.rand(*batch_size, ACT, generator=generator) * 2 - 1,
            ("next", obs_key): torch.randn(*batch_size, OBS, generator=generator),
            ("next", reward_key): torch.randn(*batch_size, 1, generator=generator),
            ("next", done_key): terminated.clone(),
            ("next", terminated_key): terminated,
        },
        batch_size,
    )


def seeded(loss_fn: Callable, *args, seed: int = 0, **kwargs):
    """Calls ``loss_fn`` after seeding, so that both losses draw the same smoothing noise."""
    torch.manual_seed(seed)
    return loss_fn(*args, **kwargs)


def assert_same_forward(aac, td3, data: TensorDictBase, seed: int = 0) -> TensorDictBase:
    """Both losses' ``forward`` on copies of ``data``: equal outputs and priorities."""
    aac_data, td3_data = data.clone(), data.clone()
    got = seeded(aac, aac_data, seed=seed)
    expected = seeded(td3, td3_data, seed=seed)
    assert got.keys() == expected.keys()
    assert_equal(got, expected)
    priority = td3.tensor_keys.priority
    assert_equal(aac_data[priority], td3_data[priority])
    return got


def outcome(func: Callable) -> type | None:
    """The type of what ``func`` raises (``None`` when it returns)."""
    try:
        func()
    except Exception as error:  # noqa: BLE001 - the type is what is compared
        return type(error)
    return None


def td3_step(loss, updater, optimizers, data: TensorDictBase, seed: int) -> TensorDictBase:
    """One TD3 update (critic, actor, target updater); returns the losses' outputs."""
    out = seeded(loss, data.clone(), seed=seed)
    for optimizer in optimizers:
        optimizer.zero_grad()
    (out["loss_actor"] + out["loss_qvalue"]).backward()
    for optimizer in optimizers:
        optimizer.step()
    updater.step()
    return out.detach()


def optimizers(loss) -> list[torch.optim.Optimizer]:
    return [
        torch.optim.Adam(loss.actor_network_params.values(True, True), lr=1e-2),
        torch.optim.Adam(loss.qvalue_network_params.values(True, True), lr=1e-2),
    ]


def assert_ring_holds_the_target(aac: AACLoss) -> None:
    assert_equal(aac.snapshot_qvalue_network_params[0].data, aac.target_qvalue_network_params.data)


# --- a process where no TD3Loss has been built (the defect of issue 14) ---------------------


def assert_no_td3loss_built_yet() -> None:
    """The state the defect needs: TD3Loss still holds its ``out_keys`` as a plain list.

    tensordict replaces that list with a property on the first TD3Loss instantiation; until
    then, an AACLoss that inherited the list could not ``select_out_keys``.
    """
    declared = vars(TD3Loss)["out_keys"]
    assert isinstance(declared, list), (
        "precondition: this process must not have built a TD3Loss yet (tensordict converts "
        f"TD3Loss.out_keys into a property on the first one); it is {type(declared)}"
    )


@check
def subclass_select_out_keys() -> None:
    """A user's subclass of AACLoss selects its outputs before any AACLoss or TD3Loss exists."""
    assert_no_td3loss_built_yet()

    class LoggedAACLoss(AACLoss):
        pass

    actor, critics, spec = make_networks()
    loss = LoggedAACLoss(actor, critics, action_spec=spec)
    assert loss.select_out_keys(*LOSS_KEYS) is loss
    assert loss.out_keys == LOSS_KEYS
    assert loss(make_batch()).keys() == set(LOSS_KEYS)


def select_and_reset(loss) -> TensorDictBase:
    """Selects the two losses, checks a call and ``reset_out_keys``; the selected output."""
    all_keys = list(loss.out_keys)
    assert loss.select_out_keys(*LOSS_KEYS) is loss
    assert loss.out_keys == LOSS_KEYS and loss.out_keys_source == all_keys
    selected = seeded(loss, make_batch())
    assert selected.keys() == set(LOSS_KEYS)
    loss.reset_out_keys()
    assert loss.out_keys == all_keys
    assert seeded(loss, make_batch()).keys() == set(all_keys)
    return selected


@check
def select_out_keys() -> None:
    """``select_out_keys`` / ``reset_out_keys`` as on TD3Loss."""
    assert_no_td3loss_built_yet()
    select_and_reset(make_aac(*make_networks()))


# Renamed observation, reward, done and terminated entries; a keyword is its key joined by "_".
RENAMED_ENTRIES = {
    "obs_key": "observation2",
    "reward_key": "reward2",
    "done_key": "done2",
    "terminated_key": "terminated2",
}


def call_with_keywords(loss_cls: type) -> TensorDictBase:
    """The tensordict-free call: keyword tensors in, a tuple in ``out_keys`` order out.

    All outputs, then only the selected ones, each equal to the tensordict call's; returns
    the latter.
    """
    data = make_batch(**RENAMED_ENTRIES)
    kwargs = {
        "_".join(key) if isinstance(key, tuple) else key: value
        for key, value in data.items(True, True)
    }
    actor, critics, spec = make_networks(obs_key=RENAMED_ENTRIES["obs_key"])
    if loss_cls is AACLoss:
        loss = make_aac(actor, critics, spec)
    else:
        loss = TD3Loss(actor, critics, action_spec=spec)
    loss.set_keys(reward="reward2", done="done2", terminated="terminated2")
    from_td = seeded(loss, data.clone())
    as_tuple = seeded(loss, **kwargs)
    assert isinstance(as_tuple, tuple) and len(as_tuple) == len(loss.out_keys)
    assert_equal(TensorDict(dict(zip(loss.out_keys, as_tuple)), []), from_td)
    loss.select_out_keys(*LOSS_KEYS)
    loss_actor, loss_qvalue = seeded(loss, **kwargs)
    assert_equal(loss_actor, from_td["loss_actor"])
    assert_equal(loss_qvalue, from_td["loss_qvalue"])
    return from_td


@check
def keyword_call() -> None:
    """The call with keyword tensors, which needs ``select_out_keys``, on AACLoss."""
    assert_no_td3loss_built_yet()
    call_with_keywords(AACLoss)


@check
def selected_and_keyword_outputs_equal_td3() -> None:
    """The two checks above give TD3Loss's values (AACLoss built before each TD3Loss)."""
    aac_selected = select_and_reset(make_aac(*make_networks()))
    actor, critics, spec = make_networks()
    assert_equal(aac_selected, select_and_reset(TD3Loss(actor, critics, action_spec=spec)))
    aac_outputs = call_with_keywords(AACLoss)
    assert_equal(aac_outputs, call_with_keywords(TD3Loss))


# --- outputs equal to TD3Loss ---------------------------------------------------------------


@check
def constructor_conventions() -> None:
    """TD3Loss's other constructor arguments give TD3Loss's outputs, and the same refusals."""
    data = make_batch()
    for kwargs in (
        {"loss_function": "l1"},
        {"loss_function": "smooth_l1"},
        {"policy_noise": 1.0, "noise_clip": 0.1},
        {"delay_actor": False},
    ):
        assert_same_forward(*make_pair(**kwargs), data)
    actor, critics, spec = make_networks()
    # one critic module expanded to three (re-sampled: seeded alike); bounds; a Composite spec
    aac = seeded(make_aac, copy.deepcopy(actor), copy.deepcopy(critics[0]), spec, num_qvalue_nets=3)
    td3 = seeded(TD3Loss, actor, critics[0], action_spec=spec, num_qvalue_nets=3)
    assert_same_forward(aac, td3, data)
    for limits in ({"bounds": (-1.0, 1.0)}, {"action_spec": Composite(action=spec)}):
        aac = AACLoss(
            *copy.deepcopy((actor, critics)), num_snapshots=1, snapshot_source="target", **limits
        )
        assert_same_forward(aac, TD3Loss(actor, critics, **limits), data)
    # a deep copy (as some pipelines make for evaluation) is the same loss
    assert_same_forward(copy.deepcopy(aac), TD3Loss(actor, critics, action_spec=spec), data)
    # neither or both of action_spec / bounds; TD3Loss's removed gamma argument
    refused = (
        {},
        {"action_spec": spec, "bounds": (-1.0, 1.0)},
        {"action_spec": spec, "gamma": 0.9},
    )
    for kwargs in refused:
        aac_outcome = outcome(lambda: AACLoss(*copy.deepcopy((actor, critics)), **kwargs))
        assert aac_outcome is not None, kwargs
        assert aac_outcome is outcome(lambda: TD3Loss(actor, critics, **kwargs)), kwargs


@check
def reductions() -> None:
    """Every ``reduction`` (``None`` means ``"mean"``), on a 2-D batch."""
    data = make_batch((2, 4))
    for reduction in (None, "none", "mean", "sum"):
        aac, td3 = make_pair(reduction=reduction)
        out = assert_same_forward(aac, td3, data)
        expected_shape = data.shape if reduction == "none" else torch.Size([])
        for key in LOSS_KEYS:
            assert out[key].shape == expected_shape, (reduction, key, out[key].shape)


@check
def prioritized_weights() -> None:
    """``priority_weight`` in the input is applied as by TD3Loss, for every setting."""
    data = make_batch()
    data["priority_weight"] = torch.rand(BATCH, generator=torch.Generator().manual_seed(2))
    data["priority_weight"][0] = 10.0  # far from uniform, so that applying it shows
    values = {}
    for setting in ("auto", True, False):
        aac, td3 = make_pair(use_prioritized_weights=setting)
        values[setting] = assert_same_forward(aac, td3, data)["loss_qvalue"]
    assert_equal(values[True], values["auto"])
    assert not torch.equal(values[True], values[False])


def shared_trunk_networks(seed: int = 0):
    """Actor and critics that share their first layer (what ``separate_losses`` is for)."""
    torch.manual_seed(seed)
    spec = Bounded(-1.0, 1.0, shape=(ACT,))
    trunk = TensorDictModule(nn.Linear(OBS, 8), in_keys=["observation"], out_keys=["hidden"])
    head = nn.Sequential(nn.Linear(8, ACT), nn.Tanh())
    actor = TensorDictSequential(
        trunk, TensorDictModule(head, in_keys=["hidden"], out_keys=["action"])
    )
    value = MLP(in_features=8 + ACT, out_features=1, num_cells=[8])
    critic = TensorDictSequential(trunk, ValueOperator(value, in_keys=["hidden", "action"]))
    return actor, critic, spec


@check
def separate_losses() -> None:
    """With a shared trunk: the same outputs and the same gradients, for both settings.

    One critic module is passed, as in TorchRL's tests: the loss expands it to two and
    re-samples their parameters, hence the seed before each construction.
    """
    data = make_batch()
    for separate in (False, True):
        actor, critic, spec = shared_trunk_networks()
        aac_actor, aac_critic = copy.deepcopy((actor, critic))  # one copy: the trunk stays shared
        aac = seeded(make_aac, aac_actor, aac_critic, spec, separate_losses=separate)
        td3 = seeded(TD3Loss, actor, critic, action_spec=spec, separate_losses=separate)
        for key in LOSS_KEYS:  # gradient of each loss on its own, as TD3 keeps them apart
            grads = []
            for loss in (aac, td3):
                loss.zero_grad()
                seeded(loss, data.clone())[key].backward()
                grads.append({name: p.grad for name, p in loss.named_parameters()})
            assert grads[0].keys() == grads[1].keys()
            assert_equal(grads[0], grads[1])


@check
def deactivate_vmap() -> None:
    """TorchRL's loop over the critics gives TD3Loss's loop values and the vmapped ones."""
    data = make_batch()
    outputs = {}
    for deactivate in (False, True):
        aac, td3 = make_pair(deactivate_vmap=deactivate)
        outputs[deactivate] = assert_same_forward(aac, td3, data)
    torch.testing.assert_close(outputs[True], outputs[False])  # a loop, not vmap: float noise


@check
def reset_parameters() -> None:
    """``reset_parameters_recursive`` re-initialises the ring with the critics it comes from,
    without TD3Loss's training-time warning about a missing target updater."""
    aac, td3 = make_pair()
    for loss in (aac, td3):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            seeded(loss.reset_parameters_recursive, seed=7)
        assert not caught, [str(w.message) for w in caught]
    assert_ring_holds_the_target(aac)
    assert_same_forward(aac, td3, make_batch())


# --- keys and value estimators ----------------------------------------------------------------


@check
def set_keys_for_every_accepted_key() -> None:
    """Every ``_AcceptedKeys`` entry renamed at once; the data written in TD3's renamed form."""
    accepted = [field.name for field in dataclasses.fields(TD3Loss._AcceptedKeys)]
    assert [field.name for field in dataclasses.fields(AACLoss._AcceptedKeys)] == accepted
    renamed = {name: f"my_{name}" for name in accepted}
    network_keys = {"action_key": renamed["action"], "value_key": renamed["state_action_value"]}
    data = make_batch(
        action_key=renamed["action"],
        reward_key=renamed["reward"],
        done_key=renamed["done"],
        terminated_key=renamed["terminated"],
    )
    data[renamed["priority_weight"]] = torch.linspace(0.1, 2.0, BATCH[0])

    aac, td3 = make_pair(network_keys)
    for loss in (aac, td3):
        loss.set_keys(**renamed)
    assert set(aac.in_keys) == set(td3.in_keys)
    assert aac.tensor_keys == td3.tensor_keys
    aac_data, td3_data = data.clone(), data.clone()
    assert_equal(seeded(aac, aac_data), seeded(td3, td3_data))
    assert "td_error" not in aac_data.keys()
    assert_equal(aac_data[renamed["priority"]], td3_data[renamed["priority"]])
    # the renamed weight is the one applied
    uniform = data.clone()
    uniform[renamed["priority_weight"]] = torch.ones(BATCH)
    weighted = seeded(aac, data.clone())["loss_qvalue"]
    assert not torch.equal(weighted, seeded(aac, uniform)["loss_qvalue"])
    # and set_keys refuses what TD3Loss refuses, the same way
    errors = []
    for loss in (aac, td3):
        try:
            loss.set_keys(not_a_key="x")
        except Exception as error:  # noqa: BLE001 - the type is what is compared
            errors.append((type(error), str(error)))
    assert len(errors) == 2 and errors[0] == errors[1], errors


@check
def value_estimators() -> None:
    """Every ValueEstimators member: accepted and equal where TD3Loss accepts it, refused alike
    where it refuses it."""
    data = make_batch()
    accepted = []
    for estimator in ValueEstimators:
        aac, td3 = make_pair()
        outcomes = []
        for loss in (aac, td3):
            try:
                loss.make_value_estimator(estimator)
                outcomes.append(type(loss.value_estimator))
            except Exception as error:  # noqa: BLE001 - the type is what is compared
                outcomes.append(type(error))
        assert outcomes[0] is outcomes[1], (estimator, outcomes)
        if not issubclass(outcomes[1], Exception):
            accepted.append(estimator)
            assert_same_forward(aac, td3, data)
    assert {ValueEstimators.TD0, ValueEstimators.TD1, ValueEstimators.TDLambda} <= set(accepted)
    # hyperparameters are passed through as by TD3Loss
    aac, td3 = make_pair()
    for loss in (aac, td3):
        loss.make_value_estimator(ValueEstimators.TDLambda, gamma=0.5, lmbda=0.7)
    assert_same_forward(aac, td3, data)


# --- state, dtype and device ------------------------------------------------------------------


@check
def state_dict_round_trip() -> None:
    """TD3Loss's state_dict plus the ring; a trained loss and updater resume exactly."""
    aac, td3 = make_pair()
    ring_keys = {key for key in aac.state_dict() if key.startswith("snapshot_")}
    assert ring_keys and set(aac.state_dict()) - ring_keys == set(td3.state_dict())
    shared = {key: value for key, value in aac.state_dict().items() if key not in ring_keys}
    assert_equal(shared, dict(td3.state_dict()))

    updater = CriticSnapshotUpdater(aac, tau=0.1)
    opts = optimizers(aac)
    data = make_batch()
    for step in range(3):
        td3_step(aac, updater, opts, data, seed=step)
    buffer = io.BytesIO()
    torch.save({"loss": aac.state_dict(), "updater": updater.state_dict()}, buffer)
    buffer.seek(0)
    checkpoint = torch.load(buffer)

    restored = make_aac(*make_networks(seed=1))  # another initialisation everywhere
    restored_updater = CriticSnapshotUpdater(restored, tau=0.1)
    restored.load_state_dict(checkpoint["loss"])
    restored_updater.load_state_dict(checkpoint["updater"])
    assert_equal(restored.state_dict(), aac.state_dict())
    opts, restored_opts = optimizers(aac), optimizers(restored)  # fresh on both sides
    for step in range(3, 5):
        expected = td3_step(aac, updater, opts, data, seed=step)
        got = td3_step(restored, restored_updater, restored_opts, data, seed=step)
        assert_equal(got, expected)
    assert_equal(restored.state_dict(), aac.state_dict())


def floating_state(loss) -> dict[str, torch.Tensor]:
    return {k: v for k, v in loss.state_dict().items() if v.is_floating_point()}


@check
def dtype_moves() -> None:
    """``.double()`` and ``.to(dtype)`` move the ring, its flat view and the updater's
    targets; training then equals TD3's in the new dtype, and the ring is cast back."""
    data = make_batch()
    data64 = data.apply(lambda x: x.double() if x.is_floating_point() else x)
    for to_double in (lambda loss: loss.double(), lambda loss: loss.to(torch.float64)):
        aac, td3 = make_pair()
        # the updaters exist before the cast, as in a pipeline that casts after building
        aac_updater, td3_updater = CriticSnapshotUpdater(aac, tau=0.1), SoftUpdate(td3, tau=0.1)
        to_double(aac)
        to_double(td3)
        assert all(v.dtype == torch.float64 for v in floating_state(aac).values())
        flat_ring = aac._cached_flat_snapshot_params.values(True, True)
        assert all(v.dtype == torch.float64 for v in flat_ring)
        aac_opts, td3_opts = optimizers(aac), optimizers(td3)
        for step in range(3):
            got = td3_step(aac, aac_updater, aac_opts, data64, seed=step)
            assert got["loss_qvalue"].dtype == torch.float64
            assert_equal(got, td3_step(td3, td3_updater, td3_opts, data64, seed=step))
            assert_ring_holds_the_target(aac)

        # Cast back after use. Only the critic loss is compared: TD3Loss's own actor_loss
        # fails after a second cast (tensordict keeps the first cast's cached detach() of
        # the critic parameters), for TD3Loss and AACLoss alike.
        aac.float()
        td3.float()
        assert all(v.dtype == torch.float32 for v in floating_state(aac).values())
        flat_ring = aac._cached_flat_snapshot_params.values(True, True)
        assert all(v.dtype == torch.float32 for v in flat_ring)
        assert_equal(seeded(aac.value_loss, data), seeded(td3.value_loss, data))


@check
def device_moves() -> None:
    """``.to(device)`` moves the ring and its flat view (on ``meta`` where there is no
    accelerator); on CUDA, training after the move equals TD3's and the ring keeps up."""
    aac = make_aac(*make_networks())
    aac.to("meta")
    assert all(v.device.type == "meta" for v in aac.state_dict().values())
    flat_ring = aac._cached_flat_snapshot_params.values(True, True)
    assert all(v.device.type == "meta" for v in flat_ring)
    if not torch.cuda.is_available():
        return
    aac, td3 = make_pair()
    aac_updater, td3_updater = CriticSnapshotUpdater(aac, tau=0.1), SoftUpdate(td3, tau=0.1)
    aac.to("cuda")
    td3.to("cuda")
    assert all(v.device.type == "cuda" for v in aac.state_dict().values())
    data = make_batch().to("cuda")
    aac_opts, td3_opts = optimizers(aac), optimizers(td3)
    for step in range(3):
        got = td3_step(aac, aac_updater, aac_opts, data, seed=step)
        assert_equal(got, td3_step(td3, td3_updater, td3_opts, data, seed=step))
        assert_ring_holds_the_target(aac)


# --- CriticSnapshotUpdater where SoftUpdate is accepted ---------------------------------------


@check
def snapshot_updater_where_soft_update_is_accepted() -> None:
    """SoftUpdate's constructor conventions, TD3 training, TorchRL's hook, its state."""
    aac, td3 = make_pair()
    # tau / eps: the same decay, the same refusals and warning
    for kwargs in ({"tau": 0.1}, {"eps": 0.9}):
        assert CriticSnapshotUpdater(aac, **kwargs).eps == SoftUpdate(td3, **kwargs).eps
    for kwargs in ({}, {"tau": 0.1, "eps": 0.9}, {"eps": 1.5}):
        aac_outcome = outcome(lambda: CriticSnapshotUpdater(aac, **kwargs))
        assert aac_outcome is not None, kwargs
        assert aac_outcome is outcome(lambda: SoftUpdate(td3, **kwargs)), kwargs
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        CriticSnapshotUpdater(aac, eps=0.1)
    assert any("eps value < 0.5" in str(w.message) for w in caught)

    # an updater silences the "no target updater" warning, as SoftUpdate does
    for loss, updater_cls in zip(make_pair(), (CriticSnapshotUpdater, SoftUpdate)):
        updater_cls(loss, tau=0.1)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            loss(make_batch())
        assert not any("No target network updater" in str(w.message) for w in caught)

    # a TD3 loop, with tau or eps: TD3's values, step for step
    data = make_batch()
    for kwargs in ({"tau": 0.1}, {"eps": 0.8}):
        aac, td3 = make_pair()
        aac_updater, td3_updater = CriticSnapshotUpdater(aac, **kwargs), SoftUpdate(td3, **kwargs)
        aac_opts, td3_opts = optimizers(aac), optimizers(td3)
        for step in range(4):
            expected = td3_step(td3, td3_updater, td3_opts, data, seed=step)
            assert_equal(td3_step(aac, aac_updater, aac_opts, data, seed=step), expected)
            assert_ring_holds_the_target(aac)
        assert_equal(aac.target_qvalue_network_params.data, td3.target_qvalue_network_params.data)

    # TorchRL's trainer hook (what TD3Trainer registers) takes it and steps it
    hook = TargetNetUpdaterHook(aac_updater)
    counter = aac_updater.counter
    hook(None)
    assert aac_updater.counter == counter + 1
    assert_ring_holds_the_target(aac)

    # its state is SoftUpdate's plus its own, and resumes
    assert set(td3_updater.state_dict()) <= set(aac_updater.state_dict())
    fresh = CriticSnapshotUpdater(make_aac(*make_networks()), tau=0.1)
    fresh.load_state_dict(aac_updater.state_dict())
    assert fresh.state_dict() == aac_updater.state_dict()


def main(names: list[str]) -> None:
    unknown = [name for name in names if name not in CHECKS]
    if unknown or not names:
        raise SystemExit(f"unknown checks {unknown}; available: {sorted(CHECKS)}")
    for name in names:
        CHECKS[name]()
        print(f"passed: {name}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
