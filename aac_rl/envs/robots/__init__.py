"""The robots that hold the pegs, as dm_control composer entities.

* :class:`~aac_rl.envs.robots.cartesian.CartesianEndEffector` (``robot="cartesian"``, the
  default): a compliant floating end effector;
* :class:`~aac_rl.envs.robots.irb4600.IRB4600` (``robot="irb4600"``): the paper's ABB IRB 4600
  arm with joint-space PD (eq. 8) or task-space impedance (eq. 9) control.

Both implement :class:`~aac_rl.envs.robots.base.Robot`, which is all the task uses.
"""

from __future__ import annotations

from aac_rl.envs.config import PegInHoleConfig
from aac_rl.envs.robots.base import Robot
from aac_rl.envs.robots.cartesian import CartesianEndEffector


def make_robot(config: PegInHoleConfig) -> Robot:
    """The robot entity ``config.robot`` names, built for ``config``."""
    if config.robot == "irb4600":
        from aac_rl.envs.robots.irb4600 import IRB4600

        return IRB4600(config)
    return CartesianEndEffector(config)


__all__ = ["CartesianEndEffector", "Robot", "make_robot"]
