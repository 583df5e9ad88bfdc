"""Each configuration knob has its physical effect in the compiled model or the dynamics."""

import math

import numpy as np
import pytest
import torch

from aac_rl.envs import PegInHoleConfig, ScriptedInsertion, make_composer_env, make_env
from aac_rl.envs.model import sector_vertices


def _geom_sizes(physics, prefix):
    """Sizes of the geoms whose (entity-local) name starts with ``prefix``."""
    m = physics.model
    names = [(m.id2name(i, "geom") or "").split("/")[-1] for i in range(m.ngeom)]
    return np.array([m.geom_size[i] for i, name in enumerate(names) if name.startswith(prefix)])


@pytest.mark.parametrize("clearance", [0.5, 1.0, 1.5])
def test_clearance_sets_the_peg_radius(clearance):
    env = make_composer_env(PegInHoleConfig(clearance_mm=clearance))  # owns the physics
    radius = _geom_sizes(env.physics, "peg")[:, 0]
    np.testing.assert_allclose(radius, (30.0 - clearance) / 2 * 1e-3)


@pytest.mark.parametrize("n_pegs", [1, 2, 3])
def test_peg_count_and_spacing(n_pegs):
    config = PegInHoleConfig(n_pegs=n_pegs, n_sectors=16, peg_spacing_mm=80.0)
    env = make_composer_env(config)
    physics = env.physics
    assert len(_geom_sizes(physics, "peg")) == n_pegs
    assert len(_geom_sizes(physics, "hole")) == n_pegs * (16 + 1)  # sectors + bottom
    tips = physics.named.data.site_xpos[[f"robot/tip{i}" for i in range(n_pegs)]][:, :2]
    if n_pegs > 1:
        gaps = [np.linalg.norm(tips[i] - tips[j]) for i in range(n_pegs) for j in range(i)]
        np.testing.assert_allclose(gaps, 0.080, atol=1e-9)


def test_sector_inner_face_touches_the_bore_and_chamfer_opens_it():
    config = PegInHoleConfig(chamfer_mm=2.0, chamfer_angle_deg=60.0, n_sectors=16)
    v = sector_vertices(config) / 1e-3
    # The chord through the two innermost corners lies at the bore radius.
    inner = v[np.isclose(v[:, 2], -config.hole_depth_mm)]
    assert np.min(inner[:, 0]) == pytest.approx(15.0)
    top = v[np.isclose(v[:, 2], 0.0)]
    assert np.min(top[:, 0]) == pytest.approx(17.0)  # radius + chamfer at the entrance
    chamfer_bottom = v[np.isclose(v[:, 0], 15.0), 2].max()
    assert -chamfer_bottom == pytest.approx(2.0 * math.tan(math.radians(60.0)))


def test_model_options():
    env = make_composer_env(PegInHoleConfig(timestep_s=0.001, n_substeps=20))
    m = env.physics.model
    assert m.opt.timestep == 0.001
    assert int(m.opt.integrator) == 3  # implicitfast (compare ints: MuJoCo 4 enums are not ints)
    assert int(m.opt.cone) == 1  # elliptic


def _drag_force(friction: float) -> float:
    """Mean Fz while a peg, pressed sideways against the bore wall, slides down 10-30 mm."""
    config = PegInHoleConfig(friction=friction, hole_noise_mm=0.0, init_rot_noise_deg=0.0,
                             comply_xy_mm_per_n=0.0, comply_rot_deg_per_nm=0.0)
    env = make_env(config, seed=0)
    td = env.reset()
    forces = []
    for step in range(60):
        # Step 0 sets the lateral target 1 mm beside the hole centre (the wall then holds the
        # peg 0.5 mm off it, pressing with ~1.5 N); every step descends 1 mm.
        action = torch.tensor([0.5 if step == 0 else 0.0, 0.0, -0.5, 0.0, 0.0, 0.0])
        td = env.step(td.set("action", action))["next"]
        z = float(td["observation"][2])
        if -30.0 < z < -10.0:
            forces.append(float(td["observation"][8]))
        if td["done"]:
            break
    assert len(forces) > 5
    return float(np.mean(forces))


def test_larger_friction_gives_larger_drag_during_insertion():
    # Fz also carries the peg's weight (-m g): the drag is the difference to no friction.
    frictionless = _drag_force(0.0)
    low, high = _drag_force(0.5) - frictionless, _drag_force(1.0) - frictionless
    assert low > 0.3  # the wall's friction resists the descent (upward load on the peg)
    assert 1.6 < high / low < 2.5  # Coulomb: drag proportional to the friction coefficient


def test_ft_is_averaged_filtered_noisy_and_biased():
    def free_fx(**kw):
        config = PegInHoleConfig(start_height_mm=40.0, **kw)
        hold = lambda td: td.set("action", torch.zeros(6))  # noqa: E731
        return make_env(config, seed=0).rollout(150, policy=hold)["next", "observation"][50:, 6]

    quiet = free_fx()
    assert quiet.abs().max() < 0.05  # hanging still: no lateral load
    noisy = free_fx(ft_noise_n=1.0)
    assert noisy.std().item() == pytest.approx(1.0, rel=0.2)
    # Same seed, same noise draws: the filtered reading is the moving average of the raw one.
    filtered = free_fx(ft_noise_n=1.0, ft_filter_window=10)
    moving_average = noisy.unfold(0, 10, 1).mean(-1)
    torch.testing.assert_close(filtered[9:], moving_average, atol=1e-5, rtol=0)
    assert filtered.std() < 0.5 * noisy.std()
    biased = free_fx(ft_force_bias_n=(2.0, 0.0, 0.0))
    assert biased.mean().item() == pytest.approx(2.0, abs=0.05)


def test_goal_depth_sets_when_success_happens():
    def steps(goal):
        config = PegInHoleConfig(goal_depth_mm=goal)
        td = make_env(config, seed=0).rollout(200, policy=ScriptedInsertion(config))
        assert td["next", "success"][-1]
        return td.shape[0], -float(td["next", "observation"][-1, 2])

    (n_short, depth_short), (n_long, depth_long) = steps(20.0), steps(40.0)
    assert n_short < n_long
    assert 20.0 <= depth_short < 22.0 and 40.0 <= depth_long < 42.0
