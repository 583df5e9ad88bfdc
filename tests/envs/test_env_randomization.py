"""Domain randomisation: exact values and ranges land in the physics and in ``dr_params``."""

import numpy as np
import pytest
import torch

from aac_rl.envs import (
    DomainRandomization,
    PegInHoleConfig,
    RandomizationConfig,
    ScriptedInsertion,
    make_env,
)


def _physics(env):
    return env.base_env.composer_env.physics


def _peg_radius(physics):
    return physics.named.model.geom_size["robot/peg0", 0]


def test_no_randomization_reports_the_config():
    config = PegInHoleConfig(friction=0.7, clearance_mm=1.2)
    td = make_env(config, seed=0).rollout(2)
    np.testing.assert_allclose(td["next", "dr_params"][:, [0, 1, 4]].numpy(),
                               [[0.7, 1.2, 0.0]] * 2, rtol=1e-6)


def test_exact_values_land_in_physics_and_dr_params():
    randomization = RandomizationConfig(friction=0.9, clearance_mm=0.6, hole_noise_mm=0.0,
                                        ft_noise_n=0.3)
    env = make_env(randomization=randomization, seed=0)
    assert isinstance(env.transform[-1], DomainRandomization)
    td = env.rollout(3)
    physics = _physics(env)
    assert (physics.model.geom_friction[:, 0][physics.model.geom_contype
                                             + physics.model.geom_conaffinity > 0] == 0.9).all()
    assert _peg_radius(physics) == pytest.approx((30.0 - 0.6) / 2 * 1e-3)
    np.testing.assert_allclose(td["next", "dr_params"][0].numpy(), [0.9, 0.6, 0.0, 0.0, 0.3],
                               rtol=1e-6)


def test_ranges_are_sampled_per_episode_within_bounds_and_seeded():
    randomization = RandomizationConfig(friction=(0.2, 1.2), clearance_mm=(0.5, 1.5),
                                        hole_noise_mm=(0.0, 2.0), ft_noise_n=(0.0, 0.5))

    def episodes(seed):
        env = make_env(randomization=randomization, seed=seed)
        rows = []
        for _ in range(12):
            td = env.rollout(2)
            rows.append(td["next", "dr_params"][0])
            # What dr_params says is what the physics simulates.
            assert _peg_radius(_physics(env)) == pytest.approx(
                (30.0 - float(rows[-1][1])) / 2 * 1e-3, rel=1e-6)
        return torch.stack(rows)

    a = episodes(5)
    assert ((a[:, 0] >= 0.2) & (a[:, 0] <= 1.2)).all() and a[:, 0].std() > 0.1
    assert ((a[:, 1] >= 0.5) & (a[:, 1] <= 1.5)).all() and a[:, 1].std() > 0.1
    assert (a[:, 2:4].abs() <= 2.0).all() and a[:, 2:4].abs().max() > 1.0
    assert ((a[:, 4] >= 0.0) & (a[:, 4] <= 0.5)).all()
    assert torch.equal(a, episodes(5))
    assert not torch.equal(a, episodes(6))


def test_clearance_change_refreshes_the_collision_bounds():
    """Without mj_setConst a grown peg keeps its old bounding volumes (and misses contacts)."""
    env = make_env(PegInHoleConfig(clearance_mm=1.5),
                   randomization=RandomizationConfig(clearance_mm=0.5), seed=0)
    env.rollout(2)
    physics = _physics(env)
    radius = (30.0 - 0.5) / 2 * 1e-3
    assert _peg_radius(physics) == pytest.approx(radius)
    aabb = physics.named.model.geom_aabb["robot/peg0"]
    assert aabb[3] == pytest.approx(radius) and aabb[4] == pytest.approx(radius)
    assert physics.named.model.geom_rbound["robot/peg0"] == pytest.approx(
        np.hypot(radius, 0.025))


def test_tighter_randomized_clearance_meets_the_wall_harder():
    def peak_force(clearance):
        config = PegInHoleConfig(clearance_mm=1.5, hole_noise_mm=0.0)
        env = make_env(config, randomization=RandomizationConfig(clearance_mm=clearance,
                                                                 hole_noise_mm=1.0), seed=2)
        td = env.rollout(200, policy=ScriptedInsertion(config))
        return td["next", "max_force"].max().item(), bool(td["next", "success"][-1])

    (loose, ok_loose), (tight, ok_tight) = peak_force(1.5), peak_force(0.5)
    assert ok_loose and ok_tight
    assert tight > loose
