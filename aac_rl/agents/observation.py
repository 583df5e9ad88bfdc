"""Fixed observation scaling: the agent sees the task in units of order one.

The task observes in physical units (mm, deg, N, Nm): the peg's depth spans tens of
millimetres while torques are hundredths of a newton-metre, so an untrained network's first
layer is dominated by the depth and a tanh actor starts saturated. Dividing each entry by a
fixed, configured scale is the simplest remedy that keeps the learning problem stationary
(running statistics would change, mid-training, the inputs the critic has learnt on) and needs
no data. It is TorchRL's ``ObservationNorm`` appended to every env the agent acts in, so the
replay buffer holds what the networks read.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import NestedKey
from torchrl.data import Composite
from torchrl.envs import ObservationNorm, Transform


def make_observation_scaling(
    scale: Sequence[float], observation_spec: Composite, key: NestedKey = "observation"
) -> list[Transform]:
    """``[ObservationNorm]`` dividing ``key`` entry-wise by ``scale``; ``[]`` when it is empty.

    Raises ``ValueError`` (naming ``observation_scale``) unless ``scale`` has one entry per
    element of the env's ``key`` vector.
    """
    if not scale:
        return []
    width = observation_spec[key].shape[-1]
    if len(scale) != width:
        raise ValueError(
            f"observation_scale has {len(scale)} entries; the env's {key!r} has {width} "
            "(allowed: one positive scale per entry, or none)"
        )
    scale_tensor = torch.tensor(scale, dtype=observation_spec[key].dtype)
    return [
        ObservationNorm(
            loc=torch.zeros_like(scale_tensor),
            scale=scale_tensor,
            in_keys=[key],
            standard_normal=True,
        )
    ]
