"""AdInfoHRLLoss: the information objective, the TD3 target and the per-option gradients."""

import math

import pytest
import torch
from pendulum_samples import pendulum_sample
from tensordict import TensorDict
from torchrl.envs import GymEnv

from aac_rl.hrl import AdInfoHRLConfig, information_term, make_adinfohrl_agent
from aac_rl.hrl.option_actor import gating

NUM_OPTIONS = 4
BATCH = 40


def _assignments() -> dict[str, torch.Tensor]:
    one_hot = torch.eye(NUM_OPTIONS).repeat(BATCH // NUM_OPTIONS, 1)
    return {
        "balanced": 0.97 * one_hot + 0.03 / NUM_OPTIONS,
        "uniform": torch.full((BATCH, NUM_OPTIONS), 1.0 / NUM_OPTIONS),
        "collapsed": torch.eye(NUM_OPTIONS)[[0] * BATCH] * 0.97 + 0.03 / NUM_OPTIONS,
    }


def test_paper_objective_prefers_confident_balanced_options():
    weights = torch.ones(BATCH)
    score = {
        name: information_term(probs, weights, c_ent=4.0, objective="paper").item()
        for name, probs in _assignments().items()
    }
    assert score["balanced"] < score["uniform"]
    assert score["balanced"] < score["collapsed"]
    # Uniform: H(o|x) = H(o) = log O, so the term is (1 - c_ent) log O.
    assert score["uniform"] == pytest.approx(-3 * math.log(NUM_OPTIONS), rel=1e-5)


def test_authors_code_objective_as_written_prefers_uniform_assignment():
    """Documents the sign caution of docs/hrl.md: the official code's term favours uniformity."""
    weights = torch.ones(BATCH)
    score = {
        name: information_term(probs, weights, c_ent=4.0, objective="authors_code").item()
        for name, probs in _assignments().items()
    }
    assert score["uniform"] < score["balanced"]
    assert score["uniform"] < score["collapsed"]


def test_importance_weights_decide_which_samples_count():
    """With all weight on confident samples of option 0, the marginal collapses onto it."""
    probs = _assignments()["balanced"]
    on_option_0 = (probs.argmax(-1) == 0).float()
    weights = on_option_0 / on_option_0.mean()
    weighted = information_term(probs, weights, c_ent=4.0, objective="paper")
    unweighted = information_term(probs, torch.ones(BATCH), c_ent=4.0, objective="paper")
    assert weighted > unweighted


@pytest.fixture
def loss(tiny_agent):
    return tiny_agent(NUM_OPTIONS).loss


def test_terminal_target_is_the_reward_and_others_bootstrap(loss):
    sample = pendulum_sample(terminated=True)
    torch.testing.assert_close(loss.target_value(sample), sample["next", "reward"].squeeze(-1))
    sample = pendulum_sample(terminated=False)
    assert not torch.allclose(loss.target_value(sample), sample["next", "reward"].squeeze(-1))


def test_critic_target_draws_the_next_option_from_the_gating_softmax(loss):
    loss.policy_noise = 0.0  # so each next option gives one exact target value
    with torch.no_grad():  # spread the target Q1 values so that the softmax is far from uniform
        loss.target_qvalue_network_params["module", "2", "weight"].mul_(60.0)
    draws = 4000
    sample = pendulum_sample(1).expand(draws).clone()
    targets = loss.target_value(sample)

    next_observation, reward = sample["next", "observation"][:1], sample["next", "reward"][0]
    with torch.no_grad():
        logits, actions = gating(
            loss.actor_network,
            loss.target_actor_network_params,
            loss.qvalue_network,
            loss.target_qvalue_network_params[0],
            next_observation,
            observation_key="observation",
            action_key="action",
        )
        critics = loss.target_qvalue_network_params
        next_values = [
            loss.critic_values(next_observation, actions[o], critics).min(0).values
            for o in range(NUM_OPTIONS)
        ]
        candidates = (reward + 0.99 * torch.stack(next_values)).squeeze(-1)
    assert (candidates.max() - candidates.min()) > 1e-3, "options must give distinct targets"
    chosen = (targets.unsqueeze(-1) - candidates).abs().argmin(-1)
    torch.testing.assert_close(targets, candidates[chosen])
    frequency = torch.bincount(chosen, minlength=NUM_OPTIONS).float() / draws
    probs = logits.softmax(-1).squeeze(0)
    assert probs.max() < 0.9, "the test needs a softmax that is not one-hot"
    # 4000 draws: the standard error of each frequency is below 0.008.
    torch.testing.assert_close(frequency, probs, atol=0.03, rtol=0)


def test_value_loss_trains_only_the_critics(loss):
    loss.value_loss(pendulum_sample())[0].backward()
    critic_grads = [p.grad for p in loss.qvalue_network_params.parameters()]
    assert all(g is not None and g.abs().sum() > 0 for g in critic_grads)
    assert all(p.grad is None for p in loss.actor_network_params.parameters())
    assert all(p.grad is None for p in loss.option_network.parameters())


def test_each_head_learns_only_from_the_samples_assigned_to_it(loss):
    # Make the option network assign every sample to option 2.
    final = loss.option_network.encoder[-1]
    with torch.no_grad():
        final.weight.zero_()
        final.bias.copy_(torch.tensor([0.0, 0.0, 5.0, 0.0]))
    actor_loss, metadata = loss.actor_loss(pendulum_sample())
    actor_loss.backward()
    torch.testing.assert_close(metadata["option_fraction"], torch.tensor([0.0, 0.0, 1.0, 0.0]))
    grads = [p.grad for p in loss.actor_network_params.parameters()]
    for option in range(NUM_OPTIONS):
        norm = sum(g[option].abs().sum() for g in grads)
        assert (norm > 0) == (option == 2), option
    assert all(p.grad is None for p in loss.qvalue_network_params.parameters())


def test_option_loss_reaches_only_the_option_network(loss):
    sample = pendulum_sample(50)
    loss.add_advantage(sample)
    assert sample["advantage"].shape == (50,)
    sample["behaviour_log_prob"] = torch.zeros(50)
    option_loss, metadata = loss.option_loss(sample)
    option_loss.backward()
    assert all(p.grad is not None for p in loss.option_network.parameters())
    assert all(p.grad is None for p in loss.qvalue_network_params.parameters())
    assert all(p.grad is None for p in loss.actor_network_params.parameters())
    torch.testing.assert_close(metadata["option_marginal"].sum(), torch.tensor(1.0))


def _train_on_two_clusters(objective: str) -> torch.Tensor:
    """p(o|x) after 300 option-network steps on two clusters of (s, a), equal advantages."""
    torch.manual_seed(0)
    config = AdInfoHRLConfig(
        num_options=2,
        hidden_sizes=(16,),
        option_hidden_sizes=(32, 32),
        objective=objective,
    )
    agent = make_adinfohrl_agent(config, GymEnv("Pendulum-v1"))
    size = 200
    centres = torch.tensor([[1.0, 0.0, 0.0, 1.0], [-1.0, 0.0, 0.0, -1.0]])
    x = centres[torch.arange(size) * 2 // size] + 0.1 * torch.randn(size, 4)
    data = TensorDict(
        observation=x[:, :3],
        action=x[:, 3:],
        advantage=torch.zeros(size),
        behaviour_log_prob=torch.zeros(size),
        batch_size=[size],
    )
    for _ in range(300):
        option_loss, _ = agent.loss.option_loss(data[torch.randint(size, (50,))])
        agent.option_optimizer.zero_grad()
        option_loss.backward()
        agent.option_optimizer.step()
    with torch.no_grad():
        return agent.loss.option_network.logits(x).softmax(-1)


def test_paper_objective_learns_one_confident_option_per_cluster():
    probs = _train_on_two_clusters("paper")
    half = probs.shape[0] // 2
    assert probs.max(-1).values.mean() > 0.9
    first, second = probs[:half].argmax(-1), probs[half:].argmax(-1)
    assert (first == first[0]).all() and (second != first[0]).all()


def test_authors_code_objective_learns_uncertain_assignments():
    """The official code's sign drives p(o|x) towards uniform: the caution in docs/hrl.md."""
    probs = _train_on_two_clusters("authors_code")
    assert probs.max(-1).values.mean() < 0.6


def test_forward_returns_the_critic_and_option_policy_losses(loss):
    out = loss(pendulum_sample())
    assert out["loss_qvalue"].shape == out["loss_actor"].shape == ()
    assert out["loss_qvalue"].requires_grad and out["loss_actor"].requires_grad
    assert set(loss.out_keys) <= set(out.keys())
