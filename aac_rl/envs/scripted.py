"""``ScriptedInsertion``: the PD/force-guided search-and-insert baseline as a TensorDict policy."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey

from aac_rl.envs.config import RESIDUAL_MODES, PegInHoleConfig
from aac_rl.envs.controller import force_control_delta, force_control_gains


class ScriptedInsertion(TensorDictModuleBase):
    """Reads ``observation``, writes the normalised ``action`` of the PD force controller.

    The controller (:mod:`aac_rl.envs.controller`) descends until the pegs push with
    ``force_target_n`` and complies laterally and in rotation with the contact force and
    torque, so the chamfer guides the pegs onto the (unobserved) true hole position. In the
    residual action modes the env already runs this controller, and the baseline is the zero
    residual.

    Works on any batch shape, e.g. ``env.rollout(200, policy=ScriptedInsertion(config))``.

    Args:
        config: the task configuration the env was built with (gains and action scales).
    """

    def __init__(self, config: PegInHoleConfig | None = None, *,
                 observation_key: NestedKey = "observation",
                 action_key: NestedKey = "action") -> None:
        super().__init__()
        config = config or PegInHoleConfig()
        self.in_keys = [observation_key]
        self.out_keys = [action_key]
        self.residual = config.action_mode in RESIDUAL_MODES
        gains = force_control_gains(config)
        for name, value in gains._asdict().items():
            self.register_buffer(name, torch.as_tensor(value, dtype=torch.float32))
        scale = [config.action_pos_scale_mm] * 3 + [config.action_rot_scale_deg] * 3
        self.register_buffer("inv_scale", 1.0 / torch.tensor(scale, dtype=torch.float32))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        obs = tensordict.get(self.in_keys[0])
        if self.residual:
            action = torch.zeros_like(obs[..., :6])
        else:
            delta = force_control_delta(obs, self.comply, self.center, self.offset)
            action = (delta * self.inv_scale).clamp(-1.0, 1.0)
        tensordict.set(self.out_keys[0], action)
        return tensordict
