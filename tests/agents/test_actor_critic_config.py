"""ActorCriticConfig: defaults, validation, mapping round trip, the authors' AAC variant."""

from __future__ import annotations

import dataclasses

import pytest

from aac_rl.agents import ActorCriticConfig


@pytest.mark.parametrize(("algo", "delay"), [("ddpg", 1), ("td3", 2), ("aac", 2)])
def test_policy_delay_defaults_to_the_algorithms_own(algo, delay):
    assert ActorCriticConfig(algo=algo).policy_delay == delay
    assert ActorCriticConfig(algo=algo, policy_delay=3).policy_delay == 3


def test_defaults_are_the_papers_code():
    config = ActorCriticConfig(algo="aac")
    assert (config.batch_size, config.actor_lr, config.critic_lr) == (200, 1e-3, 1e-3)
    assert (config.gamma, config.tau) == (0.99, 0.005)
    assert (config.exploration_noise, config.policy_noise, config.noise_clip) == (0.1, 0.2, 0.2)
    assert config.hidden_sizes == (400, 300) and config.init_random_frames == 1000
    # AAC as written in the paper: online snapshots, each snapshot's clipped double-Q averaged
    assert (config.snapshot_source, config.snapshot_reduction) == ("online", "mean_of_min")


def test_the_authors_code_variant_snapshots_the_target_critic():
    config = ActorCriticConfig.aac_authors_code(num_snapshots=10)
    assert config.algo == "aac" and config.num_snapshots == 10
    assert (config.snapshot_source, config.snapshot_interval, config.snapshot_reduction) == (
        "target",
        1,
        "mean_of_min",
    )


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("algo", "sac", "('ddpg', 'td3', 'aac')"),
        ("loss_function", "huber", "'l2'"),
        ("snapshot_source", "ema", "('online', 'target')"),
        ("snapshot_reduction", "median", "'mean_of_min'"),
        ("batch_size", 0, ">= 1"),
        ("batch_size", True, ">= 1"),
        ("init_random_frames", -1, ">= 0"),
        ("policy_delay", 0, ">= 1"),
        ("num_snapshots", 0, ">= 1"),
        ("snapshot_interval", 2.0, ">= 1"),
        ("hidden_sizes", (), "non-empty"),
        ("hidden_sizes", (64, 0), "ints >= 1"),
        ("critic_inputs", ("",), "non-empty key names"),
        ("actor_lr", 0.0, "(0, inf]"),
        ("critic_lr", -1e-3, "(0, inf]"),
        ("gamma", 1.5, "[0, 1]"),
        ("tau", 0.0, "(0, 1]"),
        ("exploration_noise", -0.1, "[0, inf]"),
        ("noise_clip", "0.2", "[0, inf]"),
        ("deactivate_vmap", "yes", "(False, True)"),
    ],
)
def test_bad_values_name_the_field_and_the_allowed_values(field, value, allowed):
    kwargs = {"algo": "td3", field: value}
    with pytest.raises(ValueError) as error:
        ActorCriticConfig(**kwargs)
    assert str(error.value).startswith(field) and allowed in str(error.value)


def test_from_dict_names_unknown_keys():
    with pytest.raises(ValueError, match=r"unknown ActorCriticConfig key\(s\) \['lr', 'n_step'\]"):
        ActorCriticConfig.from_dict({"algo": "td3", "lr": 1e-3, "n_step": 3})


def test_from_dict_accepts_yaml_lists_and_round_trips():
    config = ActorCriticConfig.from_dict(
        {"algo": "aac", "hidden_sizes": [64, 64], "critic_inputs": ["dr_params"]}
    )
    assert config.hidden_sizes == (64, 64) and config.critic_inputs == ("dr_params",)
    assert ActorCriticConfig.from_dict(config.to_dict()) == config
    assert ActorCriticConfig.from_dict(dataclasses.asdict(config)) == config
