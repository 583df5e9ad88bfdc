"""adInfoHRL as its official code ran: 1/p weights, the separate option-policy minibatch, the
start schedule, the final-layer initialisation, and the preset that combines them."""

import numpy as np
import pytest
import torch
from pendulum_samples import pendulum_sample
from tensordict import TensorDict
from torch import nn
from torchrl.data import LazyTensorStorage, ReplayBuffer

from aac_rl.hrl import (
    AdInfoHRLAgent,
    AdInfoHRLConfig,
    make_adinfohrl_agent,
    normalised_importance_weights,
)
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.trainer import train

# ----------------------------------------------------------------------------- np.max finding


class GraphTensorStandIn:
    """What numpy can see of a TensorFlow 1.x graph-mode ``tf.Tensor`` (TF 1.10, the official
    code's pin): overloaded arithmetic and ``__getitem__`` with ``__array_priority__ = 100``,
    an ``__iter__`` that raises in graph mode, and no ``max``, ``__len__``, ``__array__``,
    ``__array_interface__`` or ``__array_ufunc__`` (TF 2 added a raising ``__array__``)."""

    __array_priority__ = 100

    def __init__(self, name: str) -> None:
        self.name = name

    def __sub__(self, other):
        return ("sub", self, other)

    def __getitem__(self, index):
        return ("strided_slice", self, index)

    def __iter__(self):
        raise TypeError("Tensor objects are only iterable when eager execution is enabled.")


def test_np_max_of_a_symbolic_tensor_is_the_tensor_itself():
    """numpy finds no ``max`` method, wraps the object in a 0-d object array and reduces that
    single element to itself: the official ``Advantage - np.max(Advantage)`` is A - A = 0."""
    advantage = GraphTensorStandIn("Advantage")
    assert np.max(advantage) is advantage
    assert np.asarray(advantage).shape == ()
    assert advantage - np.max(advantage) == ("sub", advantage, advantage)


# ----------------------------------------------------------------------------- weights


def test_inverse_density_weights_are_one_over_p_normalised_by_their_mean():
    advantage = torch.tensor([3.0, -1.0, 0.5, 10.0])
    log_p = torch.tensor([0.0, -2.0, 1.5, -0.3])
    inverse_p = torch.exp(-log_p)
    torch.testing.assert_close(
        normalised_importance_weights(advantage, log_p, "inverse_density"),
        inverse_p / inverse_p.mean(),
    )
    # The paper's weights do depend on the advantage: exp(A - max A) / p, mean 1.
    paper = torch.exp(advantage - advantage.max()) * inverse_p
    torch.testing.assert_close(
        normalised_importance_weights(advantage, log_p, "advantage"), paper / paper.mean()
    )
    with pytest.raises(ValueError, match="importance_weights"):
        normalised_importance_weights(advantage, log_p, "exp_advantage")


def _option_batch(advantage: torch.Tensor) -> TensorDict:
    generator = torch.Generator().manual_seed(1)
    return TensorDict(
        {
            "observation": torch.randn(8, 3, generator=generator),
            "action": torch.rand(8, 1, generator=generator) * 4 - 2,
            "advantage": advantage,
            "behaviour_log_prob": torch.randn(8, generator=generator),
        },
        batch_size=[8],
    )


@pytest.mark.parametrize(("kind", "advantage_matters"), [("inverse_density", False),
                                                         ("advantage", True)])
def test_option_loss_ignores_the_advantage_only_with_inverse_density_weights(
    pendulum, kind, advantage_matters
):
    torch.manual_seed(0)
    config = AdInfoHRLConfig(num_options=2, hidden_sizes=(16,), option_hidden_sizes=(16,),
                             importance_weights=kind)
    loss = make_adinfohrl_agent(config, pendulum).loss

    def information(advantage):
        metadata = loss.option_loss(_option_batch(advantage))[1]
        return metadata["option_information"]

    flat, steep = torch.zeros(8), torch.linspace(-5.0, 5.0, 8)
    assert bool(information(flat) != information(steep)) is advantage_matters


# ----------------------------------------------------------------------------- minibatches


def _recording(agent: AdInfoHRLAgent) -> dict[str, list[torch.Tensor]]:
    """Wraps the loss's critic and policy losses to record the observations each one sees."""
    seen: dict[str, list[torch.Tensor]] = {"critic": [], "policy": []}
    value_loss, actor_loss = agent.loss.value_loss, agent.loss.actor_loss

    def record_value(sample):
        seen["critic"].append(sample["observation"])
        return value_loss(sample)

    def record_actor(sample):
        seen["policy"].append(sample["observation"])
        return actor_loss(sample)

    agent.loss.value_loss, agent.loss.actor_loss = record_value, record_actor
    return seen


def test_separate_policy_batch_has_its_own_rows(pendulum):
    config = AdInfoHRLConfig.authors_code(hidden_sizes=(16,), option_hidden_sizes=(16,))
    assert (config.batch_size, config.policy_batch_size, config.replay_sample_size) == (
        100, 400, 500)
    agent = make_adinfohrl_agent(config, pendulum)
    seen = _recording(agent)
    sample = pendulum_sample(config.replay_sample_size)
    metrics = [agent.update(sample) for _ in range(2)]
    assert [len(x) for x in seen["critic"]] == [100, 100]
    assert [len(x) for x in seen["policy"]] == [400]  # policy_delay 2: one option-policy step
    torch.testing.assert_close(seen["critic"][0], sample["observation"][:100])
    torch.testing.assert_close(seen["policy"][0], sample["observation"][100:])
    assert metrics[1]["option_fraction"].sum() == pytest.approx(1.0)
    with pytest.raises(ValueError, match="replay_sample_size=500"):
        agent.update(pendulum_sample(100))


def test_default_policy_step_reuses_the_critics_sample(pendulum):
    config = AdInfoHRLConfig(hidden_sizes=(16,), option_hidden_sizes=(16,), batch_size=32)
    assert config.replay_sample_size == 32
    agent = make_adinfohrl_agent(config, pendulum)
    seen = _recording(agent)
    for _ in range(2):
        agent.update(pendulum_sample(32))
    torch.testing.assert_close(seen["policy"][0], seen["critic"][1])


def test_the_two_minibatches_are_independent_uniform_draws():
    """One uniform draw with replacement of batch_size + policy_batch_size rows, split in two,
    is two independent uniform draws: the policy rows overlap the critic rows no more than
    an independent draw of theirs would."""
    torch.manual_seed(0)
    size, critic_rows, policy_rows, draws = 1000, 100, 400, 200
    replay = ReplayBuffer(storage=LazyTensorStorage(size), batch_size=critic_rows + policy_rows)
    replay.extend(TensorDict({"index": torch.arange(size)}, batch_size=[size]))
    shared = []
    for _ in range(draws):
        index = replay.sample()["index"]
        critic, policy = index[:critic_rows], index[critic_rows:]
        shared.append(torch.isin(policy, critic).float().mean().item())
    # P(a policy row is one of the critic's) = 1 - (1 - 1/size)^critic_rows ≈ 0.095.
    expected = 1 - (1 - 1 / size) ** critic_rows
    assert np.mean(shared) == pytest.approx(expected, abs=0.01)


# ----------------------------------------------------------------------------- initialisation


def _last_linear(module: nn.Module) -> nn.Linear:
    return [layer for layer in module.modules() if isinstance(layer, nn.Linear)][-1]


def test_official_final_layer_initialisation_bounds_every_final_layer(pendulum):
    torch.manual_seed(0)
    config = AdInfoHRLConfig.authors_code(hidden_sizes=(64,), option_hidden_sizes=(64,))
    loss = make_adinfohrl_agent(config, pendulum).loss
    last = {
        "option encoder": _last_linear(loss.option_network.encoder),
        "option decoder": _last_linear(loss.option_network.decoder),
    }
    for name, layer in last.items():
        assert layer.weight.abs().max() <= 3e-3, name
        assert layer.weight.abs().max() > 1e-3, name  # drawn, not zero
    for name, params in (("heads", loss.actor_network_params),
                         ("critics", loss.qvalue_network_params)):
        weights = [v for k, v in params.items(include_nested=True, leaves_only=True)
                   if k[-1] == "weight"]
        output = weights[-1]  # the last Linear's weight, stacked over heads / critics
        assert 1e-3 < output.abs().max() <= 3e-3, name
        assert weights[0].abs().max() > 3e-2, name  # hidden layers keep PyTorch's init

    default = make_adinfohrl_agent(AdInfoHRLConfig(hidden_sizes=(64,),
                                                   option_hidden_sizes=(64,)), pendulum).loss
    assert _last_linear(default.option_network.encoder).weight.abs().max() > 3e-2


# ----------------------------------------------------------------------------- schedule


def test_option_network_trains_at_learning_starts_then_every_option_update_every(pendulum):
    config = AdInfoHRLConfig(hidden_sizes=(16,), option_hidden_sizes=(16,), batch_size=8,
                             init_random_frames=100, learning_starts=20,
                             option_update_every=50, option_update_iters=1, option_batch_size=4)
    agent = make_adinfohrl_agent(config, pendulum)
    batch = pendulum_sample(10)
    batch["option"] = torch.zeros(10, dtype=torch.int64)
    batch["option_logits"] = torch.zeros(10, config.num_options)
    batch["option_action"] = batch["action"]
    trained_at = [agent.frames for _ in range(12) if agent.observe(batch) is not None]
    assert trained_at == [20, 50, 100]  # the official 1e3, 5e3, 1e4, ... at a smaller scale

    default = make_adinfohrl_agent(
        AdInfoHRLConfig(hidden_sizes=(16,), option_hidden_sizes=(16,), batch_size=8,
                        init_random_frames=100, option_update_every=50, option_update_iters=1,
                        option_batch_size=4), pendulum)
    trained_at = [default.frames for _ in range(12) if default.observe(batch) is not None]
    assert trained_at == [50, 100]


def test_trainer_learns_from_learning_starts_on_the_combined_sample(tmp_path, monkeypatch):
    """The trainer's side: updates from ``learning_starts`` (not ``init_random_frames``), each
    on ``replay_sample_size`` rows."""
    sizes: list[int] = []
    update = AdInfoHRLAgent.update

    def record(agent, sample, **kwargs):
        sizes.append(sample.numel())
        return update(agent, sample, **kwargs)

    monkeypatch.setattr(AdInfoHRLAgent, "update", record)
    overrides = [
        "algo=adinfohrl_authors_code", "env.episode_steps=40", "algo.hidden_sizes=[16]",
        "algo.option_hidden_sizes=[16]", "algo.batch_size=16", "algo.policy_batch_size=24",
        "algo.init_random_frames=80", "algo.learning_starts=30", "algo.option_update_iters=1",
        "total_frames=80", "frames_per_batch=10", "checkpoint_every=80", "eval_every=80",
        "eval_episodes=1", "progress=false", "logger=none", f"output_dir={tmp_path / 'run'}",
    ]
    summary = train(Experiment.from_config(load_config("train", overrides)))
    assert summary["updates"] == 80 - 30
    assert set(sizes) == {16 + 24}


# ----------------------------------------------------------------------------- config


def test_authors_code_preset_and_its_yaml_agree():
    config = AdInfoHRLConfig.authors_code()
    assert (config.objective, config.importance_weights) == ("authors_code", "inverse_density")
    assert (config.policy_batch_size, config.learning_starts, config.init_random_frames) == (
        400, 1000, 10_000)
    assert config.first_update_frame == 1000
    assert (config.actor_last_layer_init, config.critic_last_layer_init,
            config.option_last_layer_init) == (3e-3, 3e-3, 3e-3)
    assert AdInfoHRLConfig.authors_code(num_options=6).num_options == 6
    loaded = Experiment.from_config(load_config("train", ["algo=adinfohrl_authors_code"])).algo
    assert loaded == config
    # Today's behaviour stays the default.
    default = AdInfoHRLConfig()
    assert (default.policy_batch_size, default.learning_starts, default.importance_weights) == (
        None, None, "advantage")
    assert default.first_update_frame == default.init_random_frames


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"policy_batch_size": 0}, "policy_batch_size"),
        ({"policy_batch_size": 4.0}, "policy_batch_size"),
        ({"learning_starts": -1}, "learning_starts"),
        ({"learning_starts": 20_000}, "learning_starts"),
        ({"importance_weights": "exp"}, "importance_weights"),
        ({"critic_last_layer_init": 2.0}, "critic_last_layer_init"),
        ({"option_last_layer_init": -1e-3}, "option_last_layer_init"),
    ],
)
def test_new_fields_are_validated(overrides, field):
    with pytest.raises(ValueError, match=field):
        AdInfoHRLConfig(**overrides)
