"""Peg-in-hole assembly simulators: dm_control composer tasks exposed as TorchRL envs.

>>> from aac_rl.envs import PegInHoleConfig, make_env, ScriptedInsertion
>>> config = PegInHoleConfig(n_pegs=2, friction=1.0)
>>> env = make_env(config, seed=0)
>>> rollout = env.rollout(200, policy=ScriptedInsertion(config))
>>> bool(rollout["next", "success"][-1])
True

``PegInHoleConfig(robot="irb4600", action_mode="joint_pd" | "impedance" | ...)`` puts the
paper's ABB IRB 4600 arm in place of the Cartesian end effector (:mod:`aac_rl.envs.robots`).

Importing this package also registers the Gymnasium env ``aac_rl/PegInHole-v0`` (config
fields as keyword arguments). See ``docs/envs.md``.
"""

from aac_rl.envs.batched import BatchedPegInHoleEnv
from aac_rl.envs.composer_env import ComposerWrapper
from aac_rl.envs.config import (
    PAPER_SETTINGS,
    ROBOT_ACTION_MODES,
    PaperSetting,
    PegInHoleConfig,
    RandomizationConfig,
)
from aac_rl.envs.factory import make_batched_env, make_env
from aac_rl.envs.gym_env import GYM_ID, register_gym_env
from aac_rl.envs.randomization import DomainRandomization
from aac_rl.envs.scripted import ScriptedInsertion
from aac_rl.envs.task import DR_PARAM_NAMES, OBSERVATION_NAMES, PegInHoleTask, make_composer_env

register_gym_env()

__all__ = [
    "BatchedPegInHoleEnv",
    "ComposerWrapper",
    "DR_PARAM_NAMES",
    "DomainRandomization",
    "GYM_ID",
    "OBSERVATION_NAMES",
    "PAPER_SETTINGS",
    "PaperSetting",
    "ROBOT_ACTION_MODES",
    "PegInHoleConfig",
    "PegInHoleTask",
    "RandomizationConfig",
    "ScriptedInsertion",
    "make_batched_env",
    "make_composer_env",
    "make_env",
]
