"""Configuration validation: bad input fails early, naming the field and its range."""

import dataclasses

import pytest

from aac_rl.envs import PAPER_SETTINGS, PegInHoleConfig, RandomizationConfig, make_env


def test_defaults_are_the_papers_task():
    c = PegInHoleConfig()
    assert (c.n_pegs, c.hole_diameter_mm, c.clearance_mm, c.friction) == (1, 30.0, 1.0, 0.5)
    assert (c.hole_noise_mm, c.episode_steps, c.goal_depth_mm) == (1.0, 200, 40.0)
    assert (c.step_reward, c.success_reward, c.unsafe_reward) == (-0.1, 1.0, -1.0)
    assert c.control_timestep_s == pytest.approx(0.02)
    assert c.peg_diameter_mm == pytest.approx(29.0)


@pytest.mark.parametrize(
    ("overrides", "field", "allowed"),
    [
        ({"clearance_mm": -0.5}, "clearance_mm", "(0, 30)"),
        ({"clearance_mm": 30.0}, "clearance_mm", "(0, 30)"),
        ({"n_pegs": 4}, "n_pegs", "{1, 2, 3}"),
        ({"n_pegs": 0}, "n_pegs", "{1, 2, 3}"),
        ({"friction": -0.1}, "friction", "[0, inf]"),
        ({"action_mode": "torque"}, "action_mode", "delta_pose"),
        ({"clearance_mm": 0.3}, "timestep_s", "(0, 0.001]"),
        ({"goal_depth_mm": 50.0}, "goal_depth_mm", "(0, 45)"),
        ({"n_pegs": 2, "peg_spacing_mm": 40.0}, "peg_spacing_mm", "[50, inf]"),
        ({"timestep_s": 0.0}, "timestep_s", "(0, 0.01]"),
        ({"episode_steps": 0}, "episode_steps", "[1, 1e+06]"),
        ({"force_limit_xy_n": 0.0}, "force_limit_xy_n", "(0, inf]"),
        ({"ft_filter_window": 0}, "ft_filter_window", "[1, 1000]"),
        ({"ft_force_bias_n": (1.0, 2.0)}, "ft_force_bias_n", "3 components"),
        ({"friction": float("nan")}, "friction", "[0, inf]"),
        ({"friction": float("inf")}, "friction", "[0, inf]"),
    ],
)
def test_invalid_values_name_field_and_range(overrides, field, allowed):
    with pytest.raises(ValueError) as info:
        PegInHoleConfig(**overrides)
    assert field in str(info.value) and allowed in str(info.value)


def test_small_clearance_is_allowed_with_a_fine_timestep():
    assert PegInHoleConfig(clearance_mm=0.3, timestep_s=0.001, n_substeps=20).clearance_mm == 0.3


def test_from_dict_rejects_unknown_keys_and_lists_the_valid_ones():
    match = r"unknown PegInHoleConfig key\(s\) \['frction'\].*friction"
    with pytest.raises(ValueError, match=match):
        PegInHoleConfig.from_dict({"frction": 1.0})


def test_from_dict_accepts_yaml_lists_and_equals_direct_construction():
    c = PegInHoleConfig.from_dict({"n_pegs": 2, "ft_force_bias_n": [0.1, 0.0, 0.0]})
    assert c == PegInHoleConfig(n_pegs=2, ft_force_bias_n=(0.1, 0.0, 0.0))


def test_replace_revalidates():
    c = PegInHoleConfig()
    assert dataclasses.replace(c, friction=1.0).friction == 1.0
    with pytest.raises(ValueError, match="friction"):
        dataclasses.replace(c, friction=-1.0)


def test_paper_settings():
    assert set(PAPER_SETTINGS) == {"f05_c1", "f05_c05", "f10_c1"}
    assert PAPER_SETTINGS["f05_c05"] == (0.5, 0.5)
    c = PegInHoleConfig.from_setting("f10_c1", n_pegs=3)
    assert (c.friction, c.clearance_mm, c.n_pegs) == (1.0, 1.0, 3)
    with pytest.raises(ValueError, match="f05_c1"):
        PegInHoleConfig.from_setting("f5c1")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"friction": (1.0, 0.5)}, "low must not exceed high"),
        ({"friction": -1.0}, "friction"),
        ({"clearance_mm": (0.0, 1.0)}, "clearance_mm"),
        ({"hole_noise_mm": (0.5, 1.0, 2.0)}, "hole_noise_mm"),
        ({"ft_noise_n": (-1.0, 1.0)}, r"ft_noise_n\[0\]"),
    ],
)
def test_randomization_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RandomizationConfig(**kwargs)


def test_randomization_from_dict_and_task_dependent_bounds():
    with pytest.raises(ValueError, match="unknown RandomizationConfig key"):
        RandomizationConfig.from_dict({"mass": 1.0})
    assert RandomizationConfig.from_dict({"friction": [0.2, 0.8]}).friction == (0.2, 0.8)
    # Checked against the task before any model is compiled.
    with pytest.raises(ValueError, match="below the hole diameter"):
        make_env(randomization=RandomizationConfig(clearance_mm=31.0))
    with pytest.raises(ValueError, match="timestep_s <= 0.001"):
        make_env(randomization=RandomizationConfig(clearance_mm=(0.2, 1.0)))
