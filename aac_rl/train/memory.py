"""How much memory a population needs, estimated before its envs and networks are built.

The replay buffer dominates: TorchRL's ``LazyTensorStorage`` allocates its whole ``[T, N]``
capacity at the first write, ``buffer_size`` transitions per member. A transition holds every
entry of the env's observation spec twice (now and next), the action, the reward and the done
flags; the estimate counts them from one member's specs. The networks (weights, targets, Adam's
two moments, AAC's K snapshots) are counted from the layer widths. Too large a population
fails here, with the numbers, instead of minutes later with an allocation error.
"""

from __future__ import annotations

import torch
from torchrl.envs import EnvBase

from aac_rl.train.config import AlgorithmConfig

HEADROOM = 0.8
"""Share of the available memory a population may plan to use."""


def transition_bytes(env: EnvBase) -> int:
    """Bytes of one stored transition of ``env`` (one member, unbatched specs)."""
    def spec_bytes(spec) -> int:
        return sum(
            leaf.shape.numel() * torch.empty((), dtype=leaf.dtype).element_size()
            for leaf in spec.values(True, True)
        )
    observation = spec_bytes(env.observation_spec_unbatched)
    return (2 * observation + spec_bytes(env.full_action_spec_unbatched)
            + spec_bytes(env.full_reward_spec_unbatched) + spec_bytes(env.full_done_spec_unbatched))


def network_bytes(config: AlgorithmConfig, observation_dim: int, action_dim: int) -> int:
    """Bytes of one member's actor and critics with their targets, Adam moments and (AAC)
    snapshots: 4-byte floats."""
    sizes = tuple(config.hidden_sizes)
    def mlp(inputs: int, outputs: int) -> int:
        widths = (inputs, *sizes, outputs)
        return sum((a + 1) * b for a, b in zip(widths[:-1], widths[1:]))
    actor = mlp(observation_dim, action_dim)
    critic = mlp(observation_dim + action_dim, 1)
    critics = 2 if getattr(config, "algo", "") != "ddpg" else 1
    snapshots = getattr(config, "num_snapshots", 0) if getattr(config, "algo", "") == "aac" else 0
    copies_actor = 4  # weights, target, Adam's two moments
    copies_critic = 4 + snapshots
    options = getattr(config, "num_options", 1)
    return 4 * (copies_actor * actor * options + copies_critic * critic * critics)


def available_bytes(device: str | torch.device) -> int | None:
    """Free memory where the population's tensors live (``None``: unknown)."""
    device = torch.device(device)
    if device.type == "cuda":
        free, _ = torch.cuda.mem_get_info(device)
        return free
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def estimate_population_bytes(
    env: EnvBase, num_members: int, buffer_size: int, config: AlgorithmConfig
) -> int:
    observation_dim = env.observation_spec_unbatched["observation"].shape[-1]
    action_dim = env.full_action_spec_unbatched["action"].shape[-1]
    per_member = buffer_size * transition_bytes(env)
    per_member += network_bytes(config, observation_dim, action_dim)
    return num_members * per_member


def check_population_fits(
    env: EnvBase,
    num_members: int,
    buffer_size: int,
    config: AlgorithmConfig,
    device: str | torch.device,
) -> None:
    """Raise ``ValueError`` naming ``seeds`` and ``buffer_size`` when the estimate exceeds
    :data:`HEADROOM` of the free memory on ``device``."""
    needed = estimate_population_bytes(env, num_members, buffer_size, config)
    free = available_bytes(device)
    if free is not None and needed > HEADROOM * free:
        per_member = needed / num_members
        raise ValueError(
            f"seeds: a population of {num_members} member(s) needs about {needed / 2**30:.1f} "
            f"GiB on {device} ({per_member / 2**20:.0f} MiB per member, mostly the replay "
            f"buffer: buffer_size={buffer_size} transitions each), more than "
            f"{HEADROOM:.0%} of the {free / 2**30:.1f} GiB free; lower buffer_size or split "
            "the seeds over several populations"
        )
