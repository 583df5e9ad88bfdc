"""The env presets in configs/env/ are valid configurations (the arm's build as well)."""

import pytest
from omegaconf import OmegaConf

from aac_rl.envs import PegInHoleConfig, make_composer_env
from aac_rl.train.config import config_dir


@pytest.mark.parametrize("name", ["arm_single", "arm_dual", "arm_triple", "arm_joint_pd"])
def test_arm_presets_build(name):
    preset = OmegaConf.to_container(OmegaConf.load(config_dir() / "env" / f"{name}.yaml"))
    preset.pop("defaults")
    config = PegInHoleConfig.from_dict(preset)
    assert config.robot == "irb4600"
    env = make_composer_env(config, seed=0)
    assert env.reset().observation["observation"].shape == (12,)
