"""The arm through every adapter: TorchRL specs, Gymnasium (registration and checker), domain
randomisation, rendering and the scripted demo's video."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from torchrl.envs.utils import check_env_specs

from aac_rl.envs import GYM_ID, PegInHoleConfig, RandomizationConfig, make_env
from aac_rl.envs.demo import run_scripted_demo
from aac_rl.envs.gym_env import PegInHoleGymEnv

ARM_MODES = ["joint_pd", "impedance", "residual_force", "residual_additive"]


def _arm(action_mode, **overrides):
    return PegInHoleConfig(robot="irb4600", action_mode=action_mode, **overrides)


@pytest.mark.parametrize("action_mode", ARM_MODES)
def test_check_env_specs(action_mode):
    env = make_env(_arm(action_mode), seed=0)
    check_env_specs(env)
    td = env.rollout(3)
    assert td["next", "observation"].shape == (3, 12)
    assert env.action_spec.shape == ((12,) if action_mode == "joint_pd" else (6,))
    assert ("joint_pos" in td.keys()) == (action_mode == "joint_pd")


@pytest.mark.filterwarnings("ignore:.*Box observation space m:UserWarning")  # F/T is unbounded
@pytest.mark.parametrize("action_mode", ["joint_pd", "impedance"])
def test_passes_gymnasium_checker(action_mode):
    check_env(PegInHoleGymEnv(robot="irb4600", action_mode=action_mode), skip_render_check=True)


def test_gymnasium_registration_takes_the_robot():
    env = gymnasium.make(GYM_ID, robot="irb4600", action_mode="joint_pd", n_pegs=2)
    assert env.unwrapped.config.robot == "irb4600"
    assert env.observation_space.shape == (24,) and env.action_space.shape == (12,)
    obs, _ = env.reset(seed=1)
    reference = make_env(env.unwrapped.config, seed=1).reset()
    np.testing.assert_array_equal(obs[:12], reference["observation"].numpy())
    np.testing.assert_array_equal(obs[12:18], reference["joint_pos"].numpy())
    with pytest.raises(ValueError, match="action_mode"):
        gymnasium.make(GYM_ID, robot="irb4600", action_mode="delta_pose")
    env.close()


def test_domain_randomization_lands_in_the_arms_physics():
    randomization = RandomizationConfig(friction=0.9, clearance_mm=0.6, hole_noise_mm=0.0)
    env = make_env(_arm("impedance"), randomization=randomization, seed=0)
    td = env.rollout(3)
    physics = env.base_env.composer_env.physics
    assert physics.named.model.geom_size["robot/peg0", 0] == pytest.approx((30 - 0.6) / 2e3)
    assert physics.named.model.geom_friction["robot/peg0", 0] == pytest.approx(0.9)
    np.testing.assert_allclose(td["next", "dr_params"][0].numpy(), [0.9, 0.6, 0.0, 0.0, 0.0],
                               rtol=1e-6)


def test_render_and_demo_video(tmp_path):
    config = _arm("impedance")
    env = make_env(config, seed=0)
    env.reset()
    for camera in ("front", "robot/cell"):
        frame = env.render(camera_id=camera)
        assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 5
    result = run_scripted_demo(config, episodes=1, seed=0, video_path=str(tmp_path / "arm.mp4"))
    assert result["success_rate"] == 1.0 and (tmp_path / "arm.mp4").stat().st_size > 1000
